# GRAIL against the field on the same mazes (grail/stages/field.py; experiment=field runs it). The README's
# table is these defaults: about 7 minutes on 2 shared cores, 6 of CPU (SLAF and ARMS up to their limit,
# BFGP++ its search, Fast Downward on Observer's ground domains, 25 mazes driven per system).
defaults:
  - /planner@bfgp: bfgp   # BFGP++'s settings, as planner=bfgp takes them
  - _self_
enabled: true
learners: [observer, slaf, amdn, arms, locm]  # macq's learners (grail/field/learners.py) on the robot's random walks
traces: 8                    # the learning curve: 1, 2, 4, ... traces, up to this many or until every maze is solved
                             # and the semantic gate passes
learner_time_limit_s: 45.0   # CPU seconds of one learner on one trace count (ARMS: about 30 on one walk, 60 on two;
                             # SLAF does not end on one of 200 steps)
driven: ${task.n}            # how many of each system's solved mazes the robot drives in the simulator (0: none)
walk_length: 200             # steps of one random walk (in a 10x10 maze of the task's kind, none an evaluation maze)
larger: 5                    # larger mazes both generalized planners solve as well
larger_size: 20
bfgp:
  program_lines: 5           # searched through in about a minute of CPU on the three 6x6 training mazes
  synthesis_time_limit_s: 300.0  # wall seconds: on a busy machine that minute takes longer
