# The commander agents of the PAL team have personality TN (every robot; commander.robots=[...] sets one per robot).
defaults:
  - /personality/TN@_here_
robots: null              # null: every robot has A; or one personality (name or vector) per robot, robot 0 the leader
