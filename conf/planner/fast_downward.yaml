# Fast Downward (the build bundled with up-fast-downward), optimal A*: plan lengths are optimal.
defaults:
  - /schema/planner/fast_downward@_here_
  - _self_
search: astar(hmax())   # admissible and supports conditional effects (lmcut does not)
time_limit_s: 20.0      # per problem; a time-out counts as unsolved
memory_limit_mb: 2048
workers: 0              # 0 = one more than the cores (one waits while its search starts)
grounder: fast_downward # Fast Downward's translator. `make bench SECTIONS=grounders` measured GRAIL's STRIPS grounder
                        # (grail) against it: the same verdict and cost on every task, the task families' checks ~1.5x
                        # faster (translated ~3x faster), but its encoding (a binary variable per atom) searches ~1.4x
                        # slower per state, so search-heavy PDDL by others (IPC driverlog, logistics) takes longer
grounder_bound: 100000  # grail only: bindings it may test on a task (a 50x50 maze takes ~15,000); past it the translator
