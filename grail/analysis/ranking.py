"""Rule ranking (the paper's Fig. 10B): importance = frequency part + sensitivity part.

- frequency = the rule's uses per task in the baseline plans (Fig. 10B's "Freq", one maze: its count);
- sensitivity, ``percent`` scale = 100 x (cost without the rule - baseline cost) / baseline cost,
  costs summed over the tasks with the penalty for a failed task. On the paper's maze
  (baseline 25; 29, 35 and 500 without turn right, turn left, move forward) this gives its
  16, 40 and 1900; the ``delta`` scale is the extra actions per task instead;
- importance = ``frequency_weight`` x frequency + ``sensitivity_weight`` x sensitivity (1 and 1
  give the paper's 18, 45 and 1918).

Rules that were not ablated have no sensitivity: the often-used ones are ranked first (the paper
keeps them without a test), the never-used ones last; each row's ``basis`` says which applies
(:data:`ORDER_RULE` in words, written on Fig. 10B).
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from grail.analysis.sensitivity import BASELINE, scenario_name
from grail.errors import ConfigError

SCALES: tuple[str, ...] = ("percent", "delta")
ORDER_RULE = ("often-used rules that were not ablated rank first, whatever their importance (kept without a test, "
              "as in the paper); then the ablated rules by importance; then the other rules by importance")


def order_group(ablated: bool, frequency_class: str) -> int:
    """Where a rule's group comes in the ranking (see :data:`ORDER_RULE`): 0 often used and not ablated,
    1 ablated, 2 the rest; importance orders the rules within a group."""
    if ablated:
        return 1
    return 0 if frequency_class == "often" else 2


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
        elif freq["class"] == "often":
            row["basis"] = "often used: kept without ablation"
        else:
            row["basis"] = f"{freq['class']} used, not ablated: frequency only"
        sensitivity_part = 0.0 if math.isnan(row["sensitivity"]) else sensitivity_weight * row["sensitivity"]
        row["importance"] = frequency_weight * row["frequency"] + sensitivity_part
        row["_group"] = order_group(row["ablated"], freq["class"])
        rows.append(row)
    table = pd.DataFrame(rows)
    table = table.sort_values(["_group", "importance", "rule"], ascending=[True, False, True], kind="stable")
    table = table.drop(columns="_group").reset_index(drop=True)
    table.insert(0, "rank", range(1, len(table) + 1))
    return table


def ranking_figure(ranking: pd.DataFrame, frequency_weight: float, sensitivity_weight: float, path: Path,
                   sensitivity_scale: str) -> Path:
    """Fig. 10B: the frequency part and the sensitivity part side by side on one shared linear x-axis
    (they are summed into the importance, so one scale keeps 18 + 1900 honest), each value written
    at its bar, the importance in the labels, the order rule (:data:`ORDER_RULE`) under the title
    and a line between the groups it orders. ``sensitivity_scale`` (``percent`` or ``delta``) names
    the sensitivity's unit."""
    import textwrap

    from matplotlib.figure import Figure

    from grail.report.figures import save_figure

    shown = ranking.iloc[::-1].reset_index(drop=True)
    labels = [f"{rank}. {rule} ({cls}{'' if ablated else ', not ablated'})\nimportance {imp:.4g}"
              for rank, rule, cls, ablated, imp
              in zip(shown["rank"], shown["rule"], shown["class"], shown["ablated"], shown["importance"])]
    unit = "% increase of the total cost" if sensitivity_scale == "percent" else "extra actions in all tasks"
    parts = ((frequency_weight * shown["frequency"], "#2ca02c", f"frequency part: {frequency_weight:g} × uses per task"),
             (sensitivity_weight * shown["sensitivity"], "#d62728",
              f"sensitivity part: {sensitivity_weight:g} × sensitivity\n({unit})"))
    finite = [float(v) for values, _, _ in parts for v in values if math.isfinite(v)]
    top = max([*finite, 1e-9]) * 1.25
    groups = [order_group(bool(a), str(c)) for a, c in zip(shown["ablated"], shown["class"])]
    fig = Figure(figsize=(10, 0.7 * len(ranking) + 2.4))
    axes = fig.subplots(1, 2, sharey=True, sharex=True)  # one x-scale: the two parts add up
    for ax, (values, color, title) in zip(axes, parts):
        ax.barh(labels, [top if v == math.inf else (0.0 if math.isnan(v) else v) for v in values], color=color)
        for y, value in enumerate(values):
            text = " not ablated" if math.isnan(value) else f" {value:.4g}"
            ax.text(0 if math.isnan(value) else min(value, top), y, text, va="center", fontsize=8,
                    ha="right" if value == math.inf else "left")
        for y in range(1, len(groups)):
            if groups[y] != groups[y - 1]:
                ax.axhline(y - 0.5, color="black", lw=0.8, ls="--")
        ax.set_xlabel(title, fontsize=9)
        ax.grid(axis="x", alpha=0.3)
    axes[0].set_xlim(0, top)
    order = textwrap.fill(f"Order: {ORDER_RULE}.", 130)
    fig.suptitle(f"Rule ranking: importance = frequency part + sensitivity part\n{order}", fontsize=9)
    return save_figure(fig, path)
