# @package _global_
# The same rule library on a second task family: the goal must be reached facing a given
# direction. Strafing and backing up cannot change the heading, so a different subset survives.
defaults:
  - override /actuation: holonomic
  - override /objective: compute_cost
  - override /task: goal_facing
analysis:
  ablate: all
execution:
  mazes: 5
