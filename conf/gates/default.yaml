# Outcome gates: what a task must achieve for the run to succeed, judged against what GRAIL did not make
# (the simulator's robot, a reference that reads no PDDL). A run that fails one writes everything
# (files, report.html, MLflow metrics and artifacts), marks its MLflow run FAILED, prints one line naming
# what failed and exits with code 3 (2 is bad input). gates=null checks none.
defaults:
  - /schema/gates/default@_here_
  - _self_
goals_reached: true       # execution: every driven maze must end at its goal (and heading)
min_solved: 1.0           # plan: the fraction of evaluation tasks that must have a validated plan (0 = off)
not_below_reference: true # plan: no validated plan may be shorter than the reference, the fewest steps
                          # the robot's own moves allow (BFS over the moves the simulator observed)
max_length_ratio: null    # plan: total plan length over the reference's at most this (e.g. 1.1); null = off
