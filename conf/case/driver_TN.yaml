# @package _global_
# Table 6 case: the driver agents have personality TN, the other roles none.
defaults:
  - override /driver: TN
