# @package _global_
# Table 6 case: the commander agents have personality TS, the other roles none.
defaults:
  - override /commander: TS
