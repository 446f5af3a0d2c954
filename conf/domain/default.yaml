# PDDL rule generation: the prompt from the grounded symbols (green) plus the task family's
# human-provided text (blue, task.human_info); the validator checks the domain on the task's
# problems and errors go back to the LLM for up to max_repairs rounds. Each reply is normalised first
# (grail/domain/normalize.py: fences and prose, invisible characters, # comments, the domain's name, the
# requirements it uses; each step in domain_attempts/round<N>_normalized.txt); normalize=false checks it as sent.
prompt: domain.txt
repair_prompt: domain_repair.txt
max_repairs: 3
normalize: true
# A robot with no turn in place (it turns only while driving: a car, actuation=arcs_only) fits no 1 m cell:
# turning_radius makes the cells its measured turning radius wide (a quarter arc then ends in the cell ahead
# and aside, a forward step is one cell) and draws mazes its moves solve; fixed keeps symbols.grounding.cell_size_m
# and refuses arcs that end off it. A robot that turns in place keeps cell_size_m either way.
lattice: turning_radius
