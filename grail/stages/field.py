"""Stage ``field``: GRAIL against the field's own systems on the same mazes, in one table (``experiment=field``).

After GRAIL's own stages (its LLM domain, its planner), the same task is given to what a reviewer
would name instead. macq's learners (:mod:`grail.field.learners`) learn a domain from N random walks of
the robot's primitives (:mod:`grail.field.traces`; walks in mazes drawn from a stream no evaluation
maze is in), and each learned domain meets GRAIL's own domain gate (:func:`grail.domain.generation.
check_domain`: parse, the validator on every maze, the semantic gate, plans through walls) and Fast
Downward on the evaluation mazes, its plans' moves checked on each maze's cells; the curve doubles N
until every maze is solved and the semantic gate passes, or past ``field.traces``. BFGP++
(:mod:`grail.pddl.bfgp`) synthesises a program from the training mazes GRAIL's generalized planner was
debugged on, and both programs solve the evaluation mazes and ``field.larger`` larger ones. Every
system's plans are then driven in the simulator by the execution stage's driver (the ``driven``
column). One table, one MLflow child run per system under this run.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any, Callable

import pandas as pd
from hydra.utils import instantiate
from omegaconf import MISSING

from grail.config.bounds import bounded
from grail.domain.generation import check_domain
from grail.domain.reference import nominal_moves, observed_moves
from grail.errors import ConfigError
from grail.field.learners import LEARNERS, NEEDS, LearnedDomain, learn
from grail.field.traces import drives, walks
from grail.pddl.fast_downward import PlanResult
from grail.pddl.genplan import GeneralizedPlanner
from grail.pddl.planner import PlannerSession
from grail.sim.execution import primitives_by_action, run_execution_stage
from grail.sim.maze_world import DriveSettings, drive_settings
from grail.stages.base import RunContext, StageResult
from grail.stages.domain import DomainOutcome, check_plans, semantic_gates
from grail.stages.plan import PlanOutcome
from grail.symbols.induction import SymbolsOutcome
from grail.tasks.maze import MazeTask, fewest_steps, generate_mazes
from grail.tracking.record import PARENT_TAG
from grail.tracking.tracker import MLflowTracker

COLUMNS = ["system", "input it needs", "traces / examples / LLM calls", "mazes solved", "optimal", "semantic gate",
           "driven", "wall time s"]


@dataclass
class FieldConfig:
    """What the field stage compares (conf/field/default.yaml)."""

    enabled: bool = MISSING
    learners: list[str] = bounded(subset_of=tuple(LEARNERS))  # macq's learners on the robot's traces
    traces: int = bounded(ge=1, le=4096)  # the learning curve doubles the traces 1, 2, 4, ... up to this
    learner_time_limit_s: float = bounded(gt=0, le=86400)  # CPU seconds of one learner on one trace count
    driven: int = bounded(ge=0, le=100000)  # how many of each system's solved mazes the robot drives (0: none)
    walk_length: int = bounded(ge=1, le=100000)  # steps of one random walk
    bfgp: Any = MISSING  # BFGP++'s settings (conf/planner/bfgp.yaml)
    larger: int = bounded(ge=0, le=1000)  # larger mazes both generalized planners solve too
    larger_size: int = bounded(ge=2, le=99)  # their side


@dataclass
class FieldOutcome:
    """The comparison table, the learners' curves and BFGP++'s and the LLM planner's results on larger mazes."""

    table: pd.DataFrame
    curve: pd.DataFrame
    larger: pd.DataFrame
    # system -> traces until every maze is solved, and until the semantic gate passed too (None: not within)
    needed: dict[str, tuple[int | None, int | None]]


class FieldStage:
    name = "field"
    config_key = "field"
    schemas = {"field": FieldConfig}
    needs = (SymbolsOutcome, DomainOutcome, PlanOutcome)
    makes = FieldOutcome

    def check(self, ctx: RunContext) -> None:
        if not isinstance(ctx.part("task"), MazeTask):
            raise ConfigError(f"stages: field compares on open/blocked mazes, and {ctx.cfg.task._target_} makes "
                              "other tasks; remove field from stages or choose task=maze")

    def run(self, ctx: RunContext) -> StageResult:
        cfg, domain, plan = ctx.cfg.field, ctx.get(DomainOutcome), ctx.get(PlanOutcome)
        symbols = domain.symbols  # as on the domain's grid
        task = domain.task
        primitives = primitives_by_action(symbols, domain.domain.action_map)
        moves = (observed_moves(domain.semantic) if domain.semantic is not None and len(domain.semantic)
                 else nominal_moves(primitives, domain.cell_size_m))
        reference = plan.reference.lengths if plan.reference is not None else task.reference_lengths(moves)
        gates = semantic_gates(ctx, symbols, domain.cell_size_m)
        drive = _Drive.for_run(ctx, symbols, domain)
        grail_plans = [r.plan if v is not None and v.valid else None
                       for r, v in zip(domain.reference, domain.validations)]
        rows = [_grail_domain_row(domain, reference, ctx.timings.get("domain", math.nan))
                | {"driven": drive("grail_domain", grail_plans)}]
        curve, needed, unfinished = [], {"GRAIL domain": (0, 0)}, {}
        walk_mazes = generate_mazes(cfg.traces, task.rows, task.cols, task.blocked_fraction,
                                    seed=10_000 + task.seed)  # no evaluation maze (seed >= 0, index < n) is one
        traces = walks(walk_mazes, moves, cfg.walk_length, task.seed)
        for learner in cfg.learners:
            points, solved, first, stopped_at = _learning_curve(
                learner, traces, cfg, task,
                lambda learned: _judge(learned, domain, ctx, symbols, gates, moves, reference))
            curve += points
            needed[learner] = (solved, first["traces"] if first else None)
            if stopped_at is not None:
                unfinished[learner] = stopped_at
            best = first or max(points, key=lambda p: (p["mazes solved"], p["optimal"]))  # the fewest traces of the best
            rows.append({"system": LEARNERS[learner], "input it needs": NEEDS[learner],
                         "traces / examples / LLM calls": f"{_count(best['traces'], 'trace')} of {cfg.walk_length} steps"
                                                          + (f" (best of {points[0]['traces']}-{points[-1]['traces']})"
                                                             if first is None and len(points) > 1 else ""),
                         "mazes solved": f"{best['mazes solved']}/{len(task.instances)}",
                         "optimal": f"{best['optimal']}/{len(task.instances)}",
                         "semantic gate": best["semantic gate"], "driven": drive(learner, best["plans"]),
                         "wall time s": best["wall time s"]})
        larger_mazes = generate_mazes(cfg.larger, cfg.larger_size, cfg.larger_size, task.blocked_fraction,
                                      seed=task.seed + 1, min_distance=None) if cfg.larger else []
        larger_reference = [fewest_steps(m, moves) for m in larger_mazes]
        larger_rows = []
        planner = ctx.part("planner")
        text = domain.domain.domain_text
        larger_problems = task.problems(text, larger_mazes) if larger_mazes else []
        if isinstance(planner, GeneralizedPlanner) and planner.synthesis is not None:
            row, extra = _planner_row("GRAIL generalized planner (LLM-written program)",
                                      "the validated domain; training problems as data",
                                      _count(len(planner.synthesis.attempts) + 1, "LLM call"), plan.results, reference,
                                      ctx.timings.get("plan", math.nan), planner, text, larger_problems,
                                      larger_reference)
            rows.append(row | {"driven": drive("generalized_planner", plan.plans)})
            larger_rows += extra
        bfgp = instantiate(cfg.bfgp)
        training = task.problems(text, task.training_instances(bfgp.n_training))
        started = time.perf_counter()
        bfgp.prepare(text, training, PlannerSession(None, ctx.prompts_dir, ctx.run_dir / "field" / "bfgp"))
        results = bfgp.solve_many(text, domain.problems)
        wall = time.perf_counter() - started
        checks = check_plans(text, domain.problems, results)
        row, extra = _planner_row("BFGP++ (best-first generalized planning)",
                                  "the domain without conditional effects; training problems",
                                  f"{len(training)} examples", results, reference, wall, bfgp, text, larger_problems,
                                  larger_reference, checks)
        row["semantic gate"] = f"program: {bfgp.verdict}" if bfgp.program is None else "n/a (a planner)"
        row["driven"] = drive("bfgp", [r.plan if c is not None and c.valid else None for r, c in zip(results, checks)])
        rows.append(row)
        larger_rows += extra
        outcome = FieldOutcome(pd.DataFrame(rows, columns=COLUMNS),
                               pd.DataFrame([{k: v for k, v in p.items() if k != "plans"} for p in curve]),
                               pd.DataFrame(larger_rows), needed)
        files = self._write(ctx, outcome) | drive.files
        _track(ctx, outcome)
        summary = ["field: GRAIL against the field on the same mazes"]
        summary += ["  " + line for line in render(outcome.table).splitlines()]
        for i, until in enumerate(("every maze is solved", "every maze is solved and the semantic gate passes")):
            summary += [f"  traces until {until}: " + "; ".join(
                f"{system} {n[i]}" if n[i] is not None else
                f"{system} not known (it did not end on {_count(unfinished[system], 'trace')})"
                if system in unfinished else f"{system} more than {cfg.traces}" for system, n in needed.items())]
        if len(outcome.curve):
            summary += ["  learning curve (traces -> mazes solved):"]
            summary += ["  " + line for line in outcome.curve[["learner", "traces", "actions", "mazes solved",
                                                               "optimal", "semantic gate"]].to_string(index=False)
                        .splitlines()]
        summary += [f"  BFGP++ input: {change}" for change in (bfgp.compiled.changes if bfgp.compiled else [])]
        metrics = {"field_systems": float(len(outcome.table))}
        return StageResult(outcome, files, metrics, summary)

    def _write(self, ctx: RunContext, outcome: FieldOutcome) -> dict:
        folder = ctx.run_dir / "field"
        folder.mkdir(exist_ok=True)
        files = {"field_table": folder / "table.csv", "field_curve": folder / "learning_curve.csv",
                 "field_larger": folder / "larger_mazes.csv", "field_table_md": folder / "table.md"}
        outcome.table.to_csv(files["field_table"], index=False)
        outcome.curve.to_csv(files["field_curve"], index=False)
        outcome.larger.to_csv(files["field_larger"], index=False)
        files["field_table_md"].write_text(render(outcome.table) + "\n")
        return files


@dataclass
class _Drive:
    """The robot drives a system's plans in the simulator with the execution stage's driver
    (:func:`grail.sim.execution.run_execution_stage`), the grounded symbols' primitives for its steps."""

    ctx: RunContext
    domain: DomainOutcome
    drive: DriveSettings | None  # None: no simulator world to drive in
    files: dict[str, Any] = field(default_factory=dict)  # each system's driven table (and figure)

    @classmethod
    def for_run(cls, ctx: RunContext, symbols, domain: DomainOutcome) -> "_Drive":
        world = ctx.part("task").drivable and getattr(ctx.part("simulator"), "world_factory", None) is not None
        return cls(ctx, domain, drive_settings(ctx.cfg, domain.cell_size_m, ctx.part("simulator").world_factory)
                   if world else None)

    def __call__(self, system: str, plans: list) -> str:
        """``reached/driven`` over the first ``field.driven`` mazes with a plan, its tables in field/driven/<system>/."""
        cfg = self.ctx.cfg
        if self.drive is None or not cfg.field.driven:
            return "not driven"
        how = SimpleNamespace(semantic_check=False, mazes=cfg.field.driven, correction=cfg.execution.correction,
                              workers=cfg.execution.workers)
        folder = self.ctx.run_dir / "field" / "driven" / system
        folder.mkdir(parents=True, exist_ok=True)
        driven = run_execution_stage("", self.domain.instances, list(plans), self.domain.symbols,
                                     self.domain.domain.action_map, how, self.drive, folder, self.ctx.progress,
                                     figures=self.ctx.figures)
        self.files |= {f"field_driven_{system}_{name}": path for name, path in driven.files.items()}
        reached = int(driven.table["success"].sum()) if len(driven.table) else 0
        return f"{reached}/{len(driven.table)}"


def _optimal(lengths: list[int | None], reference: list[int | None]) -> int:
    return sum(1 for n, r in zip(lengths, reference) if n is not None and r is not None and n == r)


def _grail_domain_row(domain: DomainOutcome, reference: list[int | None], wall: float) -> dict:
    lengths = [len(r.plan) if v is not None and v.valid else None for r, v in zip(domain.reference, domain.validations)]
    n = len(domain.problems)
    return {"system": "GRAIL domain (LLM-written PDDL)", "input it needs": "grounded symbols; the task's text",
            "traces / examples / LLM calls": f"0 traces; {_count(len(domain.domain.attempts), 'LLM call')}",
            "mazes solved": f"{domain.n_solved}/{n}", "optimal": f"{_optimal(lengths, reference)}/{n}",
            "semantic gate": "passed" if domain.semantic is not None else "not run", "wall time s": wall}


def _learning_curve(learner: str, traces: list, cfg: Any, task: MazeTask,
                    judge: Callable[[LearnedDomain], dict]) -> tuple[list[dict], int | None, dict | None, int | None]:
    """One learner on 1, 2, 4, ... traces until every maze is solved and the semantic gate passes, past
    ``field.traces``, or until it does not end within its limit (more traces only take it longer). Its
    points, the traces that first solved every maze, the point that also passed the gate, the traces it
    did not end on."""
    n, points, solved = 1, [], None
    while n <= cfg.traces:
        started = time.perf_counter()
        learned = learn(learner, traces[:n], task.domain_name, cfg.learner_time_limit_s)
        point = judge(learned)
        point["wall time s"] = time.perf_counter() - started
        points.append(point)
        if point["mazes solved"] == len(task.instances):
            solved = solved or n
            if point["semantic gate"] == "passed":
                return points, solved, point, None
        if learned.stopped:
            return points, solved, None, n
        n *= 2
    return points, solved, None, None


def _judge(learned: LearnedDomain, domain: DomainOutcome, ctx: RunContext, symbols, gates, moves,
           reference: list[int | None]) -> dict:
    """A learned domain through GRAIL's domain gate, then Fast Downward on every maze, each plan's moves
    checked on the maze's cells (``plans``: the primitives of those that reach the goal, for the simulator)."""
    task, text = domain.task, learned.domain_text
    if text is None:  # the learner gave no domain: its own words
        return {"learner": learned.learner, "traces": learned.traces, "actions": learned.actions, "mazes solved": 0,
                "optimal": 0, "semantic gate": "no domain: " + learned.note, "note": learned.note,
                "plans": [None] * len(task.instances)}
    problems = task.problems(text)
    check = check_domain(text, problems, ctx.part("validator"), symbols, task, gates=gates)
    verdict = "passed" if check.errors is None else "failed: " + check.errors.splitlines()[0][:160]
    results = check.plans or ctx.part("validator").solve_many(text, problems)
    solved, lengths, plans = 0, [], []
    for maze, result in zip(task.instances, results):
        steps = [learned.primitive(step) for step in result.plan] if result.solved else []
        moved = result.solved and drives(maze, moves, steps)
        solved += moved
        lengths.append(len(result.plan) if moved else None)
        plans.append([f"({step})" for step in steps] if moved else None)
    if results and all(r.status == "error" for r in results) and results[0].reason not in verdict:
        verdict += f" (Fast Downward: {results[0].reason})"
    return {"learner": learned.learner, "traces": learned.traces, "actions": learned.actions,
            "mazes solved": solved, "optimal": _optimal(lengths, reference), "semantic gate": verdict,
            "note": learned.note, "plans": plans}


def _planner_row(system: str, needs: str, used: str, results: list[PlanResult], reference: list[int | None],
                 wall: float, planner: Any, text: str, larger_problems: list[str], larger_reference: list[int | None],
                 checks=None) -> tuple[dict, list[dict]]:
    n = len(results)
    valid = [r.solved for r in results] if checks is None else [c is not None and c.valid for c in checks]
    lengths = [len(r.plan) if ok else None for r, ok in zip(results, valid)]
    row = {"system": system, "input it needs": needs, "traces / examples / LLM calls": used,
           "mazes solved": f"{sum(valid)}/{n}", "optimal": f"{_optimal(lengths, reference)}/{n}",
           "semantic gate": "n/a (a planner)", "wall time s": wall}
    extra = []
    if larger_problems:
        started = time.perf_counter()
        big = planner.solve_many(text, larger_problems)
        big_checks = check_plans(text, larger_problems, big)
        ok = [c is not None and c.valid for c in big_checks]
        big_lengths = [len(r.plan) if good else None for r, good in zip(big, ok)]
        row["mazes solved"] += f" (+{sum(ok)}/{len(ok)} larger)"
        row["optimal"] += f" (+{_optimal(big_lengths, larger_reference)}/{len(ok)} larger)"
        extra = [{"system": system, "maze": i, "solved": good, "plan_length": length, "reference_length": bound,
                  "run_time_s": r.wall_time_s}
                 for i, (r, good, length, bound) in enumerate(zip(big, ok, big_lengths, larger_reference), start=1)]
        row["wall time s"] = wall + (time.perf_counter() - started)
    return row, extra


def render(table: pd.DataFrame) -> str:
    """The table as Markdown (the README's form)."""
    shown = table.copy()
    shown["wall time s"] = shown["wall time s"].map(lambda s: f"{s:.1f}" if isinstance(s, float) and math.isfinite(s)
                                                    else "")
    header = "| " + " | ".join(shown.columns) + " |"
    rule = "| " + " | ".join("---" for _ in shown.columns) + " |"
    return "\n".join([header, rule, *("| " + " | ".join(str(v) for v in row) + " |" for row in shown.values)])


def _track(ctx: RunContext, outcome: FieldOutcome) -> None:
    """One MLflow child run per system under this run (the parent), each with the table's numbers."""
    tracker = ctx.parts.get("tracker")
    if not isinstance(tracker, MLflowTracker) or not tracker.enabled or not tracker.run_id:
        return
    for row in outcome.table.to_dict("records"):
        child = MLflowTracker(True, tracker.tracking_uri, tracker.experiment, f"field: {row['system']}"[:100])
        child.start({k: str(v) for k, v in row.items()}, tags={PARENT_TAG: tracker.run_id, "grail.field": "system"})
        solved, _, total = str(row["mazes solved"]).partition(" ")[0].partition("/")
        optimal = str(row["optimal"]).partition(" ")[0].partition("/")[0]
        reached, _, driven = str(row["driven"]).partition("/")
        metrics = {"mazes_solved": float(solved), "mazes": float(total or 0), "optimal": float(optimal),
                   "wall_time_s": float(row["wall time s"])}
        if driven:
            metrics |= {"driven_reached": float(reached), "driven": float(driven)}
        child.log_metrics(metrics)
        child.end(keep_process=False)


STAGE = FieldStage


def _count(n: int, noun: str) -> str:
    """``n`` and the noun, plural unless one (1 trace, 2 traces)."""
    return f"{n} {noun}{'' if n == 1 else 's'}"
