"""Planning: PDDL domain generation and repair, maze problems, Fast Downward, plan validation, rule usage."""
