# The validator: Fast Downward, optimal A*. It checks every LLM-written domain on the task's
# problems, gives the optimal reference lengths and replans the sensitivity analysis's ablations.
defaults:
  - /schema/validator/fast_downward@_here_
  - _self_
search: astar(hmax())   # admissible and supports conditional effects (lmcut does not)
time_limit_s: 20.0      # per problem; a time-out counts as unsolved
memory_limit_mb: 2048
workers: 0              # 0 = one more than the cores (one waits while its search starts)
grounder: grail         # GRAIL's STRIPS grounder where it applies (the same plans, translated ~2x faster),
                        # Fast Downward's translator for the rest; fast_downward = the translator always
