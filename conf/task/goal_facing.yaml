# A second task family on the same mazes: the goal must also be reached facing a given heading.
# (The worked example of a task family: the same grail/tasks/maze.py, one flag, one YAML file.)
defaults:
  - maze
  - _self_
goal_facing: true
