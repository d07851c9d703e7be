# @package _global_
# Table 6 case: the commander agents have personality FS, the other roles none.
defaults:
  - override /commander: FS
