# The driver agents of the PAL team have personality TS.
defaults:
  - /personality/TS@_here_
