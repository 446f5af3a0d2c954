"""GRAIL against the field's own systems (``experiment=field``): macq's action-model learners fed the robot's
traces, BFGP++ (:mod:`grail.pddl.bfgp`) against the LLM-written generalized planner, one table of both."""
