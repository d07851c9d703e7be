# @package _global_
# Table 6 case: the gunner agents have personality FN, the other roles none.
defaults:
  - override /gunner: FN
