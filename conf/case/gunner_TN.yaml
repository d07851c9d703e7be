# @package _global_
# Table 6 case: the gunner agents have personality TN, the other roles none.
defaults:
  - override /gunner: TN
