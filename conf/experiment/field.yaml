# @package _global_
# GRAIL against the field's own systems (issue 37): GRAIL's LLM domain against macq's learners fed the
# robot's traces, GRAIL's LLM-written generalized planner against BFGP++, on the same mazes; one table
# (<run>/field/table.md), an MLflow child run per system under the run. Needs the field extra.
defaults:
  - /field: default
  - override /planner: generalized
stages: [simulate, symbols, domain, plan, field]
