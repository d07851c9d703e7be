# The driver agents of the PAL team have personality FN.
defaults:
  - /personality/FN@_here_
