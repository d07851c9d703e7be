# The gunner agents of the PAL team have personality FN (every robot; gunner.robots=[...] sets one per robot).
defaults:
  - /personality/FN@_here_
robots: null              # null: every robot has A; or one personality (name or vector) per robot, robot 0 the leader
