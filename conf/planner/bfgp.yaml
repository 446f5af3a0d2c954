# BFGP++ (the up-bfgp wheel's binary, run as a separate program; grail/pddl/bfgp.py): a best-first search
# for a pointer program that solves the task family's training problems, then run on every task. It takes no
# conditional effects: the domain it is given is the equivalent one grail/pddl/bfgp.py writes (each `when`
# an action of its own, each constant inside an action a pinned parameter), saved as bfgp/compiled_domain.pddl.
_target_: grail.pddl.bfgp.BFGPPlanner   # its settings' schema: BFGPPlanner.schema
program_lines: 8              # a corridor takes 6 lines; 5 lines are searched through in about a minute
extra_pointers: 0
n_training: 3                 # the same training mazes the LLM-written planner is debugged on
synthesis_time_limit_s: 300.0
time_limit_s: 10.0
memory_limit_mb: 2048
evaluation_functions: []      # BFGP++'s default: ed, ilc
