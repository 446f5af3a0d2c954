"""The deliberate mistakes the offline responder can be told to make, so repair loops have work.

Constants only (no litellm, no skills), so the config schema can list the valid choices.
"""

from __future__ import annotations

DOMAIN_MISTAKES: tuple[str, ...] = ("none", "paren", "undeclared_predicate", "arity", "no_pddl")
"""``llm.offline.domain_mistake``: the first PDDL domain of a conversation carries this mistake."""

# generalized-planner mistake -> (the function of the program that carries it, what the fix says)
MISTAKES: dict[str, tuple[str, str]] = {
    "syntax": ("apply_effects", "the def line of apply_effects lacked its colon"),
    "exception": ("read_problem", "read_problem assumed every atom has exactly one argument"),
    "timeout": ("search", "search looked at the front of the queue without taking it off, so it never advanced"),
    "ill_formed": ("format_step", "format_step wrote the parameter names instead of the objects bound to them"),
    "inapplicable": ("bindings", ("bindings checked only the atoms that actions change and skipped the fixed ones "
                                  "and the rest of the precondition")),
    "goal": ("extract_plan", "extract_plan dropped the last step of the path"),
}
GENPLAN_MISTAKES: tuple[str, ...] = ("none", *MISTAKES)
"""``llm.offline.genplan_mistake``: the first program carries this mistake (the debugging never learns which)."""
