# The generalized planner (Silver et al. 2024 style): the LLM summarizes the validated domain,
# states a strategy, writes get_plan(objects, init, goal) in Python; the program runs in the
# sandbox (grail/sandbox/runner.py) on the task family's training problems, its plans are validated, and
# failures go back to the LLM for up to max_debug rounds. The accepted program then solves every
# task; the validator (Fast Downward) gives the optimal reference lengths.
defaults:
  - /schema/planner/generalized@_here_
  - _self_
max_debug: 4
n_training: 3
time_limit_s: 5.0         # per problem, wall clock, in the sandbox
memory_limit_mb: 1024
workers: 0                # sandbox processes for the evaluation tasks; 0 = one per core
strategy_prompt: genplan_strategy.txt
prompt: genplan.txt
debug_prompt: genplan_debug.txt
