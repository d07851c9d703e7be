# The commander agents of the PAL team have personality FS.
defaults:
  - /personality/FS@_here_
