# @package _global_
# Table 6 case: the driver agents have personality TS, the other roles none.
defaults:
  - override /driver: TS
