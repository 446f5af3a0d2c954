"""The PDDL domain loop: the LLM writes a domain, the checks judge it (:mod:`.generation`), feedback words why (:mod:`.feedback`)."""
