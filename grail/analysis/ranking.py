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


def ranking_figure(ranking: pd.DataFrame, frequency_weight: float, sensitivity_weight: float, path: Path,
                   sensitivity_scale: str) -> Path:
    """Fig. 10B: frequency and sensitivity side by side, each on its own linear axis with its value
    written at the bar, and the importance they add up to in the labels (stacked bars on one log
    axis misstate the parts: the paper's 18 + 1900 would look like halves). ``sensitivity_scale``
    (``percent`` or ``delta``) names the sensitivity's unit on its axis."""
    from matplotlib.figure import Figure

    from grail.report.figures import save_figure

    shown = ranking.iloc[::-1]
    labels = [f"{rank}. {rule} ({cls})\nimportance {imp:.4g}" for rank, rule, cls, imp
              in zip(shown["rank"], shown["rule"], shown["class"], shown["importance"])]
    fig = Figure(figsize=(10, 0.7 * len(ranking) + 1.8))
    left, right = fig.subplots(1, 2, sharey=True)
    unit = "% increase of the total cost" if sensitivity_scale == "percent" else "extra actions in all tasks"
    parts = ((left, frequency_weight * shown["frequency"], "#2ca02c",
              f"frequency part: {frequency_weight:g} × uses per task"),
             (right, sensitivity_weight * shown["sensitivity"], "#d62728",
              f"sensitivity part: {sensitivity_weight:g} × sensitivity ({unit})"))
    for ax, values, color, title in parts:
        ax.barh(labels, values.fillna(0.0), color=color)
        top = float(values.max()) if values.notna().any() else 1.0
        for y, value in enumerate(values):
            ax.text(0 if math.isnan(value) else value, y, " not ablated" if math.isnan(value) else f" {value:.4g}",
                    va="center", fontsize=8)
        ax.set_xlim(0, max(top, 1e-9) * 1.25)
        ax.set_xlabel(title, fontsize=9)
        ax.grid(axis="x", alpha=0.3)
    fig.suptitle("Rule ranking: importance = frequency part + sensitivity part", fontsize=10)
    return save_figure(fig, path)
