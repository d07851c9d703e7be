# @package _global_
# Table 6 case: the driver agents have personality FS, the other roles none.
defaults:
  - override /driver: FS
