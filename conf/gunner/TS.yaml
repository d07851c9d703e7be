# The gunner agents of the PAL team have personality TS (every robot; gunner.robots=[...] sets one per robot).
defaults:
  - /personality/TS@_here_
robots: null              # null: every robot has A; or one personality (name or vector) per robot, robot 0 the leader
