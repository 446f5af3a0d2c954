"""Sensitivity analysis (the paper's Fig. 10A): remove one rule, replan every task, compare costs.

A task's cost is its plan length (the paper's "total actions"); a task that becomes unsolvable,
times out or fails in the ablated domain costs ``penalty`` instead (the paper used 500). Each
ablated domain's tasks are solved in parallel by :meth:`FastDownward.solve_many` with
``without=[rule]``: each task is translated once, and the rule's operators are removed from the
translated task before the search, which is the same as removing the action from the domain.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from grail.pddl.fast_downward import PlanResult
from grail.pddl.usage import step_action

BASELINE = "baseline"


def scenario_name(rule: str | None) -> str:
    """``"baseline"`` for the full domain, ``"no <rule>"`` for the domain without ``rule``."""
    return BASELINE if rule is None else f"no {rule}"


def task_cost(result: PlanResult, penalty: float) -> float:
    """The plan length of a solved task, else the penalty."""
    return float(len(result.plan)) if result.solved else float(penalty)


def total_cost(results: Sequence[PlanResult], penalty: float) -> float:
    """The summed cost of a scenario's tasks (what sensitivity and pruning compare)."""
    return sum(task_cost(r, penalty) for r in results)


@dataclass
class SensitivityResult:
    """The scenario table (Fig. 10A), the per-task table, and each ablated domain's planner results."""

    scenarios: pd.DataFrame
    tasks: pd.DataFrame
    results: dict[str, list[PlanResult]] = field(default_factory=dict)
    errors: dict[str, str] = field(default_factory=dict)  # rule -> why Fast Downward failed (its first line)


def sensitivity_analysis(domain_text: str, problems: Sequence[str], task_names: Sequence[str], rules: Sequence[str],
                         ablate: Sequence[str], baseline: Sequence[PlanResult], planner: Any, penalty: float,
                         progress: bool = False) -> SensitivityResult:
    """Replan every task without each rule in ``ablate``; ``baseline`` holds the full domain's results.

    ``rules`` are all of the domain's rules (the table's count columns). A Fast Downward
    *error* on an ablated domain is counted like a failure (the penalty) and kept in ``errors``,
    because the rest of the analysis can go on without that one scenario.
    """
    results: dict[str, list[PlanResult]] = {}
    errors: dict[str, str] = {}
    for rule in ablate:
        # the full domain's translation, its rule's operators removed: the same as the domain without the rule
        results[rule] = planner.solve_many(domain_text, list(problems), progress=progress, without=[rule])
        failed = next((r for r in results[rule] if r.status == "error"), None)
        if failed is not None:
            errors[rule] = failed.reason
    scenarios = [(BASELINE, list(baseline))] + [(scenario_name(rule), results[rule]) for rule in ablate]
    rows, task_rows = [], []
    for name, outcome in scenarios:
        rows.append(_scenario_row(name, outcome, rules, penalty))
        for task, result in zip(task_names, outcome):
            task_rows.append({"scenario": name, "task": task, "status": result.status,
                              "plan_length": len(result.plan) if result.solved else None,
                              "cost": task_cost(result, penalty)})
    table = pd.DataFrame(rows).set_index("scenario")
    return SensitivityResult(table, pd.DataFrame(task_rows), results, errors)


def _scenario_row(name: str, outcome: Sequence[PlanResult], rules: Sequence[str], penalty: float) -> dict[str, Any]:
    """Total actions (with the penalty), how many tasks failed, and the count of each rule."""
    counts = Counter(step_action(step) for r in outcome if r.solved for step in r.plan)
    row: dict[str, Any] = {"scenario": name, "total_actions": total_cost(outcome, penalty),
                           "solved": sum(r.solved for r in outcome),
                           "unsolvable": sum(r.status == "unsolvable" for r in outcome),
                           "timeout": sum(r.status == "timeout" for r in outcome),
                           "error": sum(r.status == "error" for r in outcome)}
    row.update({rule: counts.get(rule, 0) for rule in rules})
    return row
