# The gunner agents of the PAL team have personality TN.
defaults:
  - /personality/TN@_here_
