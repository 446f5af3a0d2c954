# @package _global_
# A rule library larger than the task needs (issue 9): the holonomic robot's six moving symbols
# give six rules; on plain mazes (reach the goal, any heading) the analysis ranks all of them and
# compute_cost prunes the ones the task family does not need while every maze stays solvable.
defaults:
  - override /actuation: holonomic
  - override /objective: compute_cost
analysis:
  ablate: all
execution:
  mazes: 5
