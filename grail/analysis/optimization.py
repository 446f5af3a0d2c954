"""The PDDL model optimization stage: usage → frequency → sensitivity → ranking → pruning → check.

Input is any domain text and problem texts (plus the full domain's planner results, when the
caller already has them); nothing here knows what the domain models. Bad input is reported and
left out where the rest can go on (a problem for another domain, one that does not parse or that
the full domain cannot solve, a rule no plan uses, a one-rule domain), and stops the stage with
one line where it cannot (a repeated action name, a domain that does not parse, no solved task).
Everything goes to ``<run_dir>/analysis/``; the caller logs that folder and the metrics to MLflow.
"""

from __future__ import annotations

import json
import logging
import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from grail.analysis.frequency import check_thresholds, frequency_table
from grail.analysis.prune import (COMPARED, PruneResult, before_after, before_after_figure, before_after_summary,
                                  choose_pruning)
from grail.analysis.ranking import rank_rules, ranking_figure
from grail.analysis.rules import domain_rules
from grail.analysis.sensitivity import SensitivityResult, sensitivity_analysis
from grail.errors import GrailError, InputError, PlanningError
from grail.pddl.fast_downward import PlanResult
from grail.pddl.usage import rule_usage
from grail.pddl.validate import ValidationResult, parse_domain_text, parse_problem_text, validate_plan
from grail.report.drawer import INLINE, FigureDrawer
from grail.infra.timing import timed

log = logging.getLogger(__name__)


@dataclass
class AnalysisOutcome:
    """Every table of the analysis, the pruned domain and what was left out and why (``notes``)."""

    rules: list[str]
    tasks: list[str]
    baseline: list[PlanResult]  # the full domain's results for ``tasks``
    usage: pd.DataFrame
    frequency: pd.DataFrame
    sensitivity: SensitivityResult
    ranking: pd.DataFrame
    pruning: PruneResult
    before_after: pd.DataFrame
    summary: pd.DataFrame
    validations: list[ValidationResult | None]
    notes: list[str] = field(default_factory=list)
    files: dict[str, Path] = field(default_factory=dict)
    metrics: dict[str, float] = field(default_factory=dict)

    @property
    def pruned_domain_text(self) -> str:
        return self.pruning.domain_text


def run_analysis_stage(domain_text: str, problems: Sequence[str], baseline_plans: Sequence[PlanResult] | None,
                       planner: Any, analysis_cfg: Any, objective_cfg: Any, run_dir: Path, progress: bool = False,
                       task_names: Sequence[str] | None = None, figures: FigureDrawer = INLINE) -> AnalysisOutcome:
    """Run the whole analysis on a domain and its tasks and write its files under ``run_dir/analysis``.

    ``baseline_plans`` are the full domain's results for ``problems`` (same order), or None to
    plan them here. ``task_names`` (e.g. file names) default to task001, task002, ... Raises
    InputError or PlanningError (one line) only when no analysis is possible; the rest are notes.
    """
    check_thresholds(analysis_cfg.often_share, analysis_cfg.never_share)
    notes: list[str] = []
    timings: dict[str, float] = {}
    rules = domain_rules(domain_text)
    domain = parse_domain_text(domain_text)
    if not problems:
        raise InputError("no problems given: the analysis needs at least one task to plan")
    names = list(task_names) if task_names is not None else [f"task{i + 1:03d}" for i in range(len(problems))]
    if len(names) != len(problems) or (baseline_plans is not None and len(baseline_plans) != len(problems)):
        given = len(baseline_plans) if baseline_plans is not None else "no"
        raise InputError(f"{len(problems)} problems but {len(names)} task names and {given} baseline results: "
                         "they must match")
    try:
        tasks, task_problems, parsed, baseline = _baseline_tasks(domain, domain_text, problems, names, baseline_plans,
                                                                 planner, progress, notes, timings)
    except GrailError:  # no task to analyse: keep what was learned about each one before stopping
        write_notes(Path(run_dir) / "analysis", notes)
        raise
    usage = rule_usage([r.plan for r in baseline], rules)
    frequency = frequency_table(usage, analysis_cfg.often_share, analysis_cfg.never_share)
    notes += [f"rule {rule!r} is used by no plan of the {len(tasks)} task(s): classed never used"
              for rule in rules if frequency.loc[rule, "total"] == 0]
    if len(rules) == 1:
        notes.append(f"the domain has one rule ({rules[0]!r}): there is nothing to rank it against, and nothing "
                     "can be pruned (a domain needs at least one rule)")
    longest = max(len(r.plan) for r in baseline)
    if longest >= analysis_cfg.penalty:
        notes.append(f"analysis.penalty={analysis_cfg.penalty:g} is not above the longest baseline plan ({longest} "
                     "steps): a failed task would look cheaper than a solved one; raise analysis.penalty")
    ablate = rules if analysis_cfg.ablate == "all" else [r for r in rules if frequency.loc[r, "class"] == "rarely"]
    if not ablate:
        notes.append("no rule is rarely used, so none was ablated (set analysis.ablate=all to ablate every rule)")

    with timed(timings, "sensitivity"):
        sensitivity = sensitivity_analysis(domain_text, task_problems, tasks, rules, ablate, baseline, planner,
                                           analysis_cfg.penalty, progress)
    notes += [f"Fast Downward failed on the domain without {rule!r} (counted as the penalty): {text}"
              for rule, text in sensitivity.errors.items()]
    ranking = rank_rules(frequency, sensitivity.scenarios, len(tasks), analysis_cfg.frequency_weight,
                         analysis_cfg.sensitivity_weight, analysis_cfg.sensitivity_scale)
    with timed(timings, "pruning"):
        pruning = choose_pruning(domain_text, task_problems, ranking, sensitivity, baseline, planner,
                                 objective_cfg.max_cost_increase_pct, analysis_cfg.penalty, progress)
    ranking["decision"] = ["prune" if rule in pruning.pruned else "keep" for rule in ranking["rule"]]
    validations = _validate(pruning.domain_text, parsed, pruning.results, tasks, notes)
    per_task = before_after(tasks, baseline, pruning.results, validations)
    summary = before_after_summary(per_task)
    for note in notes:
        log.warning("analysis: %s", note)
    result = AnalysisOutcome(rules, tasks, baseline, usage, frequency, sensitivity, ranking, pruning, per_task,
                                 summary, validations, notes)
    result.files = _write(Path(run_dir) / "analysis", result, objective_cfg, analysis_cfg, figures)
    result.metrics = _metrics(result, timings, len(problems))
    (result.files["metrics"]).write_text(json.dumps(result.metrics, indent=2))
    return result


def _baseline_tasks(domain: Any, domain_text: str, problems: Sequence[str], names: Sequence[str],
                    baseline_plans: Sequence[PlanResult] | None, planner: Any, progress: bool, notes: list[str],
                    timings: dict[str, float]) -> tuple[list[str], list[str], list[Any], list[PlanResult]]:
    """The tasks the analysis can use (names, texts, parsed problems, full-domain results); the rest become notes."""
    usable = _usable_problems(domain, problems, names, notes)
    if not usable:
        raise InputError(f"none of the {len(problems)} problem(s) can be used with domain {domain.name}: "
                         + notes[0] + _more(notes))
    if baseline_plans is None:
        with timed(timings, "baseline"):
            fresh = planner.solve_many(domain_text, [problems[i] for i, _ in usable], progress=progress)
        baseline_by_index = {i: r for (i, _), r in zip(usable, fresh)}
    else:
        baseline_by_index = {i: baseline_plans[i] for i, _ in usable}
    before = len(notes)
    kept = _solved_tasks(domain, usable, baseline_by_index, names, notes)
    if not kept:
        statuses = Counter("refused by the validator" if baseline_by_index[i].solved else baseline_by_index[i].status
                           for i, _ in usable)
        counts = ", ".join(f"{n} {status}" for status, n in statuses.items())
        first, result = usable[0][0], baseline_by_index[usable[0][0]]
        why = result.reason if not result.solved else notes[before].split(" left out: ", 1)[1]
        raise PlanningError(f"no task is solved with the full domain ({counts} of {len(usable)}), so there is no "
                            f"baseline; problem {names[first]}: {why}" + _more(notes))
    return ([names[i] for i, _ in kept], [problems[i] for i, _ in kept], [p for _, p in kept],
            [baseline_by_index[i] for i, _ in kept])


def _usable_problems(domain: Any, problems: Sequence[str], names: Sequence[str],
                     notes: list[str]) -> list[tuple[int, Any]]:
    """(index, parsed problem) of the problems that parse and are written for this domain."""
    usable = []
    for i, (name, text) in enumerate(zip(names, problems)):
        try:
            problem = parse_problem_text(text)
        except PlanningError as error:
            notes.append(f"problem {name} left out: {error}")
            continue
        if str(problem.domain_name).lower() != str(domain.name).lower():
            notes.append(f"problem {name} left out: it is for domain {problem.domain_name}, not {domain.name}")
            continue
        usable.append((i, problem))
    return usable


def _solved_tasks(domain: Any, usable: Sequence[tuple[int, Any]], baseline: dict[int, PlanResult],
                  names: Sequence[str], notes: list[str]) -> list[tuple[int, Any]]:
    """The tasks whose full-domain plan exists and passes the validator; the rest become notes."""
    kept = []
    for i, problem in usable:
        result = baseline[i]
        if not result.solved:
            notes.append(f"problem {names[i]} left out: not solved with the full domain ({result.status}: "
                         f"{result.reason})")
            continue
        check = _check(domain, problem, result.plan)
        if isinstance(check, str) or not check.valid:
            why = check if isinstance(check, str) else (check.first_failure or "the goal is not reached")
            notes.append(f"problem {names[i]} left out: its full-domain plan does not validate ({why})")
            continue
        kept.append((i, problem))
    return kept


def _check(domain: Any, problem: Any, plan: Sequence[str]) -> ValidationResult | str:
    """The validator's verdict, or its one-line reason when it cannot judge this domain."""
    try:
        return validate_plan(domain, problem, plan)
    except PlanningError as error:
        return str(error)


def _validate(domain_text: str, problems: Sequence[Any], results: Sequence[PlanResult], tasks: Sequence[str],
              notes: list[str]) -> list[ValidationResult | None]:
    """Re-validate the pruned domain's plan of every task with the independent validator."""
    domain = parse_domain_text(domain_text)
    checks: list[ValidationResult | None] = []
    for task, problem, result in zip(tasks, problems, results):
        check = _check(domain, problem, result.plan) if result.solved else None
        if isinstance(check, str):
            notes.append(f"the pruned domain's plan for {task} could not be validated: {check}")
            check = None
        elif check is not None and not check.valid:
            notes.append(f"the pruned domain's plan for {task} does not validate: {check.first_failure}")
        elif check is None:
            notes.append(f"the pruned domain does not solve {task} ({result.status})")
        checks.append(check)
    return checks


def _more(notes: Sequence[str]) -> str:
    """ "; and N more note(s) in analysis/notes.txt" when one line cannot hold them all."""
    return f"; and {len(notes) - 1} more note(s) in analysis/notes.txt" if len(notes) > 1 else ""


def write_notes(folder: Path, notes: Sequence[str]) -> Path:
    """``notes.txt``: one line per thing left out, assumed or worth knowing."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "notes.txt"
    path.write_text("".join(f"- {note}\n" for note in notes) or "no problems found\n")
    return path


def _write(folder: Path, result: AnalysisOutcome, objective_cfg: Any, analysis_cfg: Any,
           figures: FigureDrawer) -> dict[str, Path]:
    folder.mkdir(parents=True, exist_ok=True)
    files = {"usage": folder / "rule_usage.csv", "frequency": folder / "frequency.csv",
             "sensitivity": folder / "fig10a_sensitivity.csv", "sensitivity_tasks": folder / "sensitivity_tasks.csv",
             "ranking": folder / "fig10b_ranking.csv", "pruning": folder / "pruning_steps.csv",
             "pruned_domain": folder / "domain_pruned.pddl", "before_after": folder / "before_after_tasks.csv",
             "summary": folder / "before_after.csv", "notes": folder / "notes.txt", "metrics": folder / "metrics.json"}
    result.usage.to_csv(files["usage"])
    result.frequency.to_csv(files["frequency"], index_label="rule")
    result.sensitivity.scenarios.to_csv(files["sensitivity"])
    result.sensitivity.tasks.to_csv(files["sensitivity_tasks"], index=False)
    result.ranking.to_csv(files["ranking"], index=False)
    result.pruning.steps.to_csv(files["pruning"], index=False)
    header = (f"; pruned for objective {objective_cfg.name}: removed "
              f"{', '.join(result.pruning.pruned) or 'nothing'}; kept {', '.join(result.pruning.kept)}\n")
    files["pruned_domain"].write_text(header + result.pruning.domain_text)
    result.before_after.to_csv(files["before_after"], index=False)
    result.summary.to_csv(files["summary"])
    write_notes(folder, result.notes)
    figures.draw_into(files, "ranking_figure", ranking_figure, result.ranking, analysis_cfg.frequency_weight,
                      analysis_cfg.sensitivity_weight, path=folder / "fig10b_ranking.png",
                      sensitivity_scale=analysis_cfg.sensitivity_scale)
    figures.draw_into(files, "before_after_figure", before_after_figure, result.before_after, result.pruning.pruned,
                      path=folder / "fig10c_before_after.png")
    return files


def _metrics(result: AnalysisOutcome, timings: dict[str, float], n_problems: int) -> dict[str, float]:
    """Flat numbers for MLflow: sizes, each rule's rank and importance, the before/after means, timings."""
    metrics: dict[str, float] = {
        "analysis_rules": float(len(result.rules)), "analysis_tasks": float(len(result.tasks)),
        "analysis_tasks_left_out": float(n_problems - len(result.tasks)),
        "analysis_rules_ablated": float(result.ranking["ablated"].sum()),
        "analysis_rules_pruned": float(len(result.pruning.pruned)),
        "analysis_pruned_plans_valid": float(sum(1 for v in result.validations if v is not None and v.valid)),
    }  # (the notes are words, in analysis/notes.txt: a count of them measures nothing)
    for _, row in result.ranking.iterrows():
        key = str(row["rule"]).replace(" ", "_")
        metrics[f"analysis_rank_{key}"] = float(row["rank"])
        metrics[f"analysis_importance_{key}"] = float(row["importance"])
        if not math.isnan(row["sensitivity"]):
            metrics[f"analysis_sensitivity_{key}"] = float(row["sensitivity"])
    for key, _ in COMPARED:
        for when in ("before", "after"):
            mean = pd.to_numeric(result.before_after[f"{key}_{when}"], errors="coerce").mean()
            if not math.isnan(mean):
                metrics[f"analysis_{key}_{when}"] = float(mean)
    metrics.update({f"analysis_time_{k}_s": v for k, v in timings.items()})
    return metrics
