# PDDL rule generation: the prompt from the grounded symbols (green) plus the task family's
# human-provided text (blue, task.human_info); the validator checks the domain on the task's
# problems and errors go back to the LLM for up to max_repairs rounds. Each reply is normalised first
# (grail/domain/normalize.py: fences and prose, invisible characters, # comments, the domain's name, the
# requirements it uses; each step in domain_attempts/round<N>_normalized.txt); normalize=false checks it as sent.
prompt: domain.txt
repair_prompt: domain_repair.txt
max_repairs: 3
normalize: true
