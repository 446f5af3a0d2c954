# The validator: Fast Downward, optimal A*. It checks every LLM-written domain on the task's
# problems, gives the optimal reference lengths and replans the sensitivity analysis's ablations.
defaults:
  - /schema/validator/fast_downward@_here_
  - _self_
search: astar(hmax())   # admissible and supports conditional effects (lmcut does not)
time_limit_s: 20.0      # per problem; a time-out counts as unsolved
memory_limit_mb: 2048
workers: 0              # 0 = one more than the cores (one waits while its search starts)
grounder: fast_downward # Fast Downward's translator. `make bench SECTIONS=grounders` measured GRAIL's STRIPS grounder
                        # (grail) against it: the same verdict and cost on every task, the task families' tasks 1.2-1.9x
                        # faster in all (translated ~2.5x faster), but its encoding (a binary variable per atom) searches
                        # 1.3-1.5x slower per state, so search-heavy PDDL by others (IPC driverlog, logistics00), which
                        # grail-analyze takes, is slower: grail is not faster everywhere the validator is used
grounder_bound: 100000  # grail only: bindings it may test on a task (a 50x50 maze takes ~15,000); past it the translator
