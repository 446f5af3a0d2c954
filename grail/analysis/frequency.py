"""Frequency analysis (the paper's Fig. 8, first box): each rule is often, rarely or never used.

The input is the rule-usage table of :func:`grail.pddl.usage.rule_usage` over the baseline
plans. A rule's *share* is its uses divided by all plan steps; the class follows from two
thresholds in the ``analysis`` config, the "often" one by default an even split of the steps
among the rules (what a reader calls "often": doing at least its part of the work). Shares, not raw counts, so the same thresholds work for
short and long plans and for any number of tasks.
"""

from __future__ import annotations

import pandas as pd

from grail.errors import ConfigError
from grail.pddl.usage import TOTAL_ROW

CLASSES: tuple[str, ...] = ("often", "rarely", "never")


def check_thresholds(often_share: float | None, never_share: float) -> None:
    """The two thresholds must leave room for "rarely" (ConfigError naming both otherwise)."""
    if often_share is not None and not never_share < often_share:
        raise ConfigError(f"analysis.never_share={never_share} must be below analysis.often_share={often_share}")


def often_threshold(often_share: float | None, n_rules: int) -> float:
    """The share of all steps from which a rule is "often used": ``often_share``, or when it is
    None an even split, 1 / (number of rules): a rule doing at least its fair part of the work."""
    return often_share if often_share is not None else 1.0 / max(n_rules, 1)


def class_rule(often_share: float | None, never_share: float, n_rules: int) -> str:
    """The classification rule in words, for the report."""
    bound = often_threshold(often_share, n_rules)
    why = f"an even split among the {n_rules} rules" if often_share is None else "analysis.often_share"
    never = "is in no plan" if never_share == 0 else f"makes up at most {never_share:.1%} of the steps"
    return (f"a rule is often used when it makes up at least {bound:.1%} of all plan steps ({why}), never used "
            f"when it {never}, rarely used otherwise")


def frequency_table(usage: pd.DataFrame, often_share: float | None, never_share: float) -> pd.DataFrame:
    """Per rule: total uses, uses per task (mean), share of all steps and its class.

    ``often`` when the share is at least :func:`often_threshold` (``often_share``, or 1/n for n
    rules), ``never`` when it is at most ``never_share`` (0 = the rule is in no plan), ``rarely``
    otherwise. On the default mazes: move forward (77 % of steps) often, the turns (10-13 %) rarely.
    """
    check_thresholds(often_share, never_share)
    steps = float(usage.loc[TOTAL_ROW, "total"])
    rules = usage.drop(index=TOTAL_ROW)
    share = rules["total"] / steps if steps > 0 else rules["total"] * 0.0
    table = pd.DataFrame({"total": rules["total"].astype(int), "per_task": rules["mean"], "share": share},
                         index=rules.index)
    bound = often_threshold(often_share, len(rules))
    table["class"] = [_class_of(s, t, bound, never_share) for s, t in zip(table["share"], table["total"])]
    return table


def _class_of(share: float, total: int, often_bound: float, never_share: float) -> str:
    if total == 0 or share <= never_share:
        return "never"
    return "often" if share >= often_bound else "rarely"
