# GRAIL against the field on the same mazes (grail/stages/field.py; experiment=field runs it).
defaults:
  - /planner@bfgp: bfgp   # BFGP++'s settings, as planner=bfgp takes them
  - _self_
enabled: true
learners: [observer, locm]   # macq's learners (grail/field/learners.py) on the robot's random walks
traces: 32                   # the learning curve: 1, 2, 4, ... traces, up to this many
walk_length: 200             # steps of one random walk (in a 10x10 maze of the task's kind, none an evaluation maze)
larger: 5                    # larger mazes both generalized planners solve as well
larger_size: 20
