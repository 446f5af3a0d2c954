# @package _global_
# The same rule library on a second task family: the goal must be reached facing a given
# direction. Strafing and backing up cannot change the heading, so a different subset survives.
defaults:
  - override /actuation: holonomic
  - override /objective: compute_cost
analysis:
  ablate: all
domain:
  mazes:
    goal_facing: true
execution:
  mazes: 5
