# @package _global_
# Table 6 case: the gunner agents have personality FS, the other roles none.
defaults:
  - override /gunner: FS
