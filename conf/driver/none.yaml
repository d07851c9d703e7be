# The driver agents of the PAL team have personality none.
defaults:
  - /personality/none@_here_
