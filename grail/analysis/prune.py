"""Pruning for an objective, and what it buys in Fast Downward (before vs after, side by side).

Both objectives share one rule: try the rules from the least to the most important, remove a
rule when the domain without it (and without the rules already removed) still solves every
task within the objective's cost limit, and replan to check that combination, since two rules
that can stand in for each other can each go alone but not both. ``planning_efficiency`` allows
no extra cost (it keeps every rule whose removal raises cost); ``compute_cost`` allows any
(it keeps only what solvability needs). Often-used rules that were not ablated are kept, as in
the paper; at least one rule always stays.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from grail.analysis.rules import without_rules
from grail.analysis.sensitivity import SensitivityResult, total_cost
from grail.pddl.fast_downward import PlanResult
from grail.pddl.validate import ValidationResult
from grail.report.figures import save_figure

COMPARED: tuple[tuple[str, str], ...] = (
    ("translate_time_s", "translate (grounding) time [s]"),
    ("ground_actions", "ground actions"),
    ("search_time_s", "search time [s]"),
    ("plan_length", "plan length"),
)


def objective_verdict(results: Sequence[PlanResult], baseline_total: float, penalty: float,
                      max_cost_increase_pct: float | None) -> str | None:
    """None when the results meet the objective; otherwise why not, in a few words."""
    failed = sum(not r.solved for r in results)
    if failed:
        return f"{failed} of {len(results)} task(s) no longer solved"
    if max_cost_increase_pct is None:
        return None
    cost = total_cost(results, penalty)
    increase = 100.0 * (cost - baseline_total) / baseline_total if baseline_total > 0 else (math.inf if cost else 0)
    if increase > max_cost_increase_pct + 1e-9:
        return f"total cost rises {increase:.1f}% ({baseline_total:g} -> {cost:g}; limit {max_cost_increase_pct:g}%)"
    return None


@dataclass
class PruneResult:
    """The rules removed and kept, the pruned domain, its planner results and each decision made."""

    pruned: list[str]
    kept: list[str]
    domain_text: str
    results: list[PlanResult]
    steps: pd.DataFrame


def choose_pruning(domain_text: str, problems: Sequence[str], ranking: pd.DataFrame, sensitivity: SensitivityResult,
                   baseline: Sequence[PlanResult], planner: Any, max_cost_increase_pct: float | None, penalty: float,
                   progress: bool = False) -> PruneResult:
    """Greedy pruning over the ranking, least important first (see the module docstring)."""
    baseline_total = total_cost(baseline, penalty)
    rules = list(ranking["rule"])
    pruned: list[str] = []
    current = list(baseline)
    steps = []
    for _, row in ranking.iloc[::-1].iterrows():
        rule = row["rule"]
        verdict: str | None
        if not row["ablated"] and row["class"] == "often":
            verdict, planned = "often used: kept", "not planned"
        elif len(rules) - len(pruned) <= 1:
            verdict, planned = "the last rule: a domain needs one", "not planned"
        elif row["ablated"] and (alone := objective_verdict(sensitivity.results[rule], baseline_total, penalty,
                                                             max_cost_increase_pct)):
            # with an optimal search, removing more rules never lowers the cost again
            verdict, planned = f"without it alone: {alone}", "ablation"
        else:
            if not pruned and row["ablated"]:
                outcome, planned = sensitivity.results[rule], "ablation"  # the ablation planned this very domain
            else:
                outcome, planned = planner.solve_many(domain_text, list(problems), progress=progress,
                                                      without=pruned + [rule]), "replanned"
            verdict = objective_verdict(outcome, baseline_total, penalty, max_cost_increase_pct)
            if verdict is None:
                pruned.append(rule)
                current = outcome
        steps.append({"rule": rule, "importance": row["importance"], "planned": planned,
                      "decision": "prune" if rule in pruned else "keep",
                      "reason": verdict or "objective still met without it",
                      "total_cost_after": total_cost(current, penalty)})
    kept = [rule for rule in rules if rule not in pruned]
    text = without_rules(domain_text, pruned) if pruned else domain_text
    return PruneResult(pruned, kept, text, current, pd.DataFrame(steps))


def before_after(task_names: Sequence[str], before: Sequence[PlanResult], after: Sequence[PlanResult],
                 validations: Sequence[ValidationResult | None]) -> pd.DataFrame:
    """Per task: status, translate time, ground actions, search time and plan length, before and after."""
    rows = []
    for task, b, a, check in zip(task_names, before, after, validations):
        row: dict[str, Any] = {"task": task, "status_before": b.status, "status_after": a.status,
                               "valid_after": None if check is None else check.valid}
        for key, _ in COMPARED:
            row[f"{key}_before"] = _value(b, key)
            row[f"{key}_after"] = _value(a, key)
        rows.append(row)
    return pd.DataFrame(rows)


def _value(result: PlanResult, key: str) -> float | None:
    if key == "plan_length":
        return float(len(result.plan)) if result.solved else None
    value = getattr(result, key)
    return None if value is None else float(value)


def before_after_summary(per_task: pd.DataFrame) -> pd.DataFrame:
    """The means over the tasks side by side, with the relative change, plus solved and valid counts."""
    rows = []
    for key, label in COMPARED:
        before = pd.to_numeric(per_task[f"{key}_before"], errors="coerce").mean()
        after = pd.to_numeric(per_task[f"{key}_after"], errors="coerce").mean()
        change = 100.0 * (after - before) / before if before else math.nan
        rows.append({"metric": f"mean {label}", "before": before, "after": after, "change_pct": change})
    rows.append({"metric": "tasks solved", "before": float((per_task["status_before"] == "solved").sum()),
                 "after": float((per_task["status_after"] == "solved").sum()), "change_pct": math.nan})
    rows.append({"metric": "plans valid (validator)", "before": math.nan,
                 "after": float((per_task["valid_after"] == True).sum()), "change_pct": math.nan})  # noqa: E712
    return pd.DataFrame(rows).set_index("metric")


def before_after_figure(per_task: pd.DataFrame, pruned: Sequence[str], path: Path) -> Path:
    """Four panels (translate time, ground actions, search time, plan length): mean and spread, before vs after."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3.2 * len(COMPARED), 3.4))
    axes = fig.subplots(1, len(COMPARED))
    for ax, (key, label) in zip(axes, COMPARED):
        values = [pd.to_numeric(per_task[f"{key}_{when}"], errors="coerce").dropna() for when in ("before", "after")]
        means = [v.mean() if len(v) else 0.0 for v in values]
        spreads = [v.std(ddof=0) if len(v) > 1 else 0.0 for v in values]
        ax.bar(["full domain", "pruned"], means, yerr=spreads, color=["#7f7f7f", "#1f77b4"], capsize=4)
        ax.set_title(label, fontsize=9)
        ax.grid(axis="y", alpha=0.3)
    removed = ", ".join(pruned) if pruned else "nothing"
    fig.suptitle(f"What pruning bought ({len(per_task)} tasks; removed: {removed})", fontsize=10)
    return save_figure(fig, path)
