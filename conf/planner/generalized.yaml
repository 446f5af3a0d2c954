# The generalized planner (Silver et al. 2024 style): the LLM summarizes the validated domain,
# states a strategy, writes get_plan(objects, init, goal) in Python; the program runs in the
# sandbox (grail/sandbox.py) on training mazes, its plans are validated, and failures go back to
# the LLM for up to max_debug rounds. The accepted program then solves every evaluation maze.
# Fast Downward (validator) still checks the domain and gives the optimal reference lengths.
defaults:
  - /schema/planner/generalized@_here_
  - _self_
max_debug: 4
n_training: 3
training_size: 6          # training mazes are 6 x 6 (small: they are written into the prompt)
training_blocked_fraction: 0.3
time_limit_s: 5.0         # per problem, wall clock, in the sandbox
memory_limit_mb: 1024
workers: 0                # sandbox processes for the evaluation mazes; 0 = one per core
validator:
  search: astar(hmax())   # optimal: the reference plan lengths
  time_limit_s: 20.0
  memory_limit_mb: 2048
  workers: 0
