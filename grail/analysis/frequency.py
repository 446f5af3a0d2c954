"""Frequency analysis (the paper's Fig. 8, first box): each rule is often, rarely or never used.

The input is the rule-usage table of :func:`grail.pddl.usage.rule_usage` over the baseline
plans. A rule's *share* is its uses divided by all plan steps; the class follows from two
thresholds in the ``analysis`` config. Shares, not raw counts, so the same thresholds work for
short and long plans and for any number of tasks.
"""

from __future__ import annotations

import pandas as pd

from grail.errors import ConfigError
from grail.pddl.usage import TOTAL_ROW

CLASSES: tuple[str, ...] = ("often", "rarely", "never")


def check_thresholds(often_share: float, never_share: float) -> None:
    """The two thresholds must leave room for "rarely" (ConfigError naming both otherwise)."""
    if not never_share < often_share:
        raise ConfigError(f"analysis.never_share={never_share} must be below analysis.often_share={often_share}")


def frequency_table(usage: pd.DataFrame, often_share: float, never_share: float) -> pd.DataFrame:
    """Per rule: total uses, uses per task (mean), share of all steps and its class.

    ``often`` when the share is at least ``often_share``, ``never`` when it is at most
    ``never_share`` (0 = the rule is in no plan), ``rarely`` otherwise.
    """
    check_thresholds(often_share, never_share)
    steps = float(usage.loc[TOTAL_ROW, "total"])
    rules = usage.drop(index=TOTAL_ROW)
    share = rules["total"] / steps if steps > 0 else rules["total"] * 0.0
    table = pd.DataFrame({"total": rules["total"].astype(int), "per_task": rules["mean"], "share": share},
                         index=rules.index)
    table["class"] = [_class_of(s, t, often_share, never_share) for s, t in zip(table["share"], table["total"])]
    return table


def _class_of(share: float, total: int, often_share: float, never_share: float) -> str:
    if total == 0 or share <= never_share:
        return "never"
    return "often" if share >= often_share else "rarely"
