"""Rule-usage statistics over many plans (the paper's Fig. 9), input to the frequency analysis.

The standard deviation is the population one (``ddof=0``, divide by the number of plans). The
paper's Fig. 9 decides it: "turn right" has total 75 over 25 mazes (mean exactly 3.00), so the
sum of squared deviations is an even integer (a sum of integers d_i with sum 0 has sum of
squares of the same parity as 0); sd 0.89 then needs that sum to be 20 with ddof=0
(sqrt(20/25) = 0.894), while ddof=1 would need 19 (sqrt(19/24) = 0.890), which is odd and
therefore impossible. (The "move forward" row, max 20, min 18, mean 18.08, sd 0.33, fits
neither convention: with max 20 the only counts are 24 x 18 and 1 x 20, sd 0.39 (ddof=0) or
0.40 (ddof=1), so that row is inconsistent in the paper.)
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from grail.errors import InputError

TOTAL_ROW = "total steps"
COLUMNS: tuple[str, ...] = ("total", "max", "min", "mean", "std")


def step_action(step: str) -> str:
    """The action name of a plan step: ``"(move a b up)"`` -> ``"move"``."""
    tokens = step.strip().lower().removeprefix("(").removesuffix(")").split()
    if not tokens:
        raise InputError(f"plan step {step!r} names no action")
    return tokens[0]


def rule_usage(plans: list[Sequence[str]], action_names: list[str], ddof: int = 0) -> pd.DataFrame:
    """Per rule (action) and for all steps: total uses over the plans and max/min/mean/std per plan.

    One row per name in ``action_names`` (rules never used get zeros, so pruning can see them),
    then a ``"total steps"`` row for plan lengths. ``ddof=0`` is the population standard
    deviation, which matches the paper (see the module docstring). A step whose action is not
    in ``action_names`` raises InputError: counting it nowhere would hide a mismatch.
    """
    if not plans:
        raise InputError("rule_usage needs at least one plan")
    names = [name.lower() for name in action_names]
    if len(set(names)) != len(names):
        raise InputError(f"action names repeat: {action_names}")
    if TOTAL_ROW in names:
        raise InputError(f"{TOTAL_ROW!r} cannot be an action name")
    counts = np.zeros((len(plans), len(names) + 1), dtype=int)
    for i, plan in enumerate(plans):
        for step in plan:
            name = step_action(step)
            if name not in names:
                raise InputError(f"plan {i} uses action {name!r}, which is not among {names}")
            counts[i, names.index(name)] += 1
        counts[i, -1] = len(plan)
    table = pd.DataFrame(
        {
            "total": counts.sum(axis=0),
            "max": counts.max(axis=0),
            "min": counts.min(axis=0),
            "mean": counts.mean(axis=0),
            "std": counts.std(axis=0, ddof=ddof) if len(plans) > ddof else np.full(len(names) + 1, np.nan),
        },
        index=pd.Index([*names, TOTAL_ROW], name="rule"),
    )
    return table
