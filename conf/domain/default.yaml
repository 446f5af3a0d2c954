# PDDL rule generation: the prompt from the grounded symbols (green) plus the task family's
# human-provided text (blue, task.human_info); the validator checks the domain on the task's
# problems and errors go back to the LLM for up to max_repairs rounds.
prompt: domain.txt
repair_prompt: domain_repair.txt
max_repairs: 3
