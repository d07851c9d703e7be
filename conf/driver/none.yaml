# The driver agents of the PAL team have personality none (every robot; driver.robots=[...] sets one per robot).
defaults:
  - /personality/none@_here_
robots: null              # null: every robot has A; or one personality (name or vector) per robot, robot 0 the leader
