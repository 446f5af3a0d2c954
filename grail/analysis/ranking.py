"""Rule ranking (the paper's Fig. 10B): importance = frequency part + sensitivity part.

- frequency = the rule's uses per task in the baseline plans (Fig. 10B's "Freq", one maze: its count);
- sensitivity, ``percent`` scale = 100 x (cost without the rule - baseline cost) / baseline cost,
  costs summed over the tasks with the penalty for a failed task. On the paper's maze
  (baseline 25; 29, 35 and 500 without turn right, turn left, move forward) this gives its
  16, 40 and 1900; the ``delta`` scale is the extra actions per task instead;
- importance = ``frequency_weight`` x frequency + ``sensitivity_weight`` x sensitivity (1 and 1
  give the paper's 18, 45 and 1918).

Rules that were not ablated have no sensitivity: the often-used ones are ranked first (the paper
keeps them without a test), the never-used ones last; each row's ``basis`` says which applies.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from grail.analysis.sensitivity import BASELINE, scenario_name
from grail.errors import ConfigError

SCALES: tuple[str, ...] = ("percent", "delta")


def sensitivity_value(extra_cost: float, baseline_cost: float, n_tasks: int, scale: str) -> float:
    """The extra cost a removal causes on the configured scale (see the module docstring)."""
    if scale == "percent":
        if baseline_cost > 0:
            return 100.0 * extra_cost / baseline_cost
        # A baseline of 0 (every goal already true): any extra cost is infinitely many percent,
        # none is 0 % (not inf * 0, which is NaN).
        return math.inf if extra_cost > 0 else 0.0
    if scale == "delta":
        return extra_cost / n_tasks
    raise ConfigError(f"analysis.sensitivity_scale={scale!r}: choose one of: {', '.join(SCALES)}")


def rank_rules(frequency: pd.DataFrame, scenarios: pd.DataFrame, n_tasks: int, frequency_weight: float,
               sensitivity_weight: float, scale: str) -> pd.DataFrame:
    """One row per rule, most important first, with rank, class, frequency, sensitivity and importance."""
    base = float(scenarios.loc[BASELINE, "total_actions"])
    rows = []
    for rule, freq in frequency.iterrows():
        name = scenario_name(str(rule))
        row = {"rule": rule, "class": freq["class"], "frequency": float(freq["per_task"]),
               "ablated": name in scenarios.index, "extra_cost": math.nan, "tasks_failed_without": math.nan,
               "sensitivity": math.nan}
        if row["ablated"]:
            scenario = scenarios.loc[name]
            row["extra_cost"] = float(scenario["total_actions"]) - base
            row["tasks_failed_without"] = int(n_tasks - scenario["solved"])
            row["sensitivity"] = sensitivity_value(row["extra_cost"], base, n_tasks, scale)
            row["basis"] = "frequency + sensitivity"
            group = 1
        elif freq["class"] == "often":
            row["basis"] = "often used: kept without ablation"
            group = 0
        else:
            row["basis"] = f"{freq['class']} used, not ablated: frequency only"
            group = 2
        sensitivity_part = 0.0 if math.isnan(row["sensitivity"]) else sensitivity_weight * row["sensitivity"]
        row["importance"] = frequency_weight * row["frequency"] + sensitivity_part
        row["_group"] = group
        rows.append(row)
    table = pd.DataFrame(rows)
    table = table.sort_values(["_group", "importance", "rule"], ascending=[True, False, True], kind="stable")
    table = table.drop(columns="_group").reset_index(drop=True)
    table.insert(0, "rank", range(1, len(table) + 1))
    return table


def ranking_figure(ranking: pd.DataFrame, frequency_weight: float, sensitivity_weight: float, path: Path) -> Path:
    """Fig. 10B as bars: each rule's importance split into its weighted frequency and sensitivity parts."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shown = ranking.iloc[::-1]
    labels = [f"{rank}. {rule} ({cls})" for rank, rule, cls in zip(shown["rank"], shown["rule"], shown["class"])]
    frequency_part = frequency_weight * shown["frequency"]
    sensitivity_part = (sensitivity_weight * shown["sensitivity"]).fillna(0.0)
    fig, ax = plt.subplots(figsize=(7.5, 0.55 * len(ranking) + 1.5))
    ax.barh(labels, frequency_part, color="#2ca02c", label="frequency part")
    ax.barh(labels, sensitivity_part, left=frequency_part, color="#d62728", label="sensitivity part")
    for y, total in enumerate(frequency_part + sensitivity_part):
        ax.text(total, y, f" {total:.4g}", va="center", fontsize=8)
    ax.set_xscale("symlog", linthresh=1.0)  # the paper's 18 vs 1918: both readable
    ax.set_xlabel("importance (symlog scale)")
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
