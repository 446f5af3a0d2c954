# @package _global_
# The paper's Fig. 11: symbolic re-use against Q-learning retraining on a colour maze. The symbol
# stage runs as usual; its grounded symbols write the colour-maze domain. The open/blocked maze
# stages and the driving of plans are not part of this experiment.
defaults:
  - /color_maze: default
  - override /task: color_maze
stages: [simulate, symbols, color_maze]
