"""Stage ``domain``: grounded symbols in, a PDDL domain out, checked on the task family's problems.

Order follows the paper's Figs. 5C and 7: the prompt from the symbols plus the task family's
human-provided text → the LLM's domain → parse + the validator (Fast Downward) on every problem,
repairing with the errors (:mod:`grail.domain.generation`) → every plan checked by the
independent validator. The plans of the chosen planner, and the rule usage, are the ``plan``
stage's.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Sequence

import pandas as pd
from omegaconf import MISSING

from grail.config.bounds import bounded
from grail.domain.effects import probe, probe_feedback
from grail.domain.lattice import check_ground, fit_lattice, fitted_task, on_lattice, symbols_lattice
from grail.domain.reference import observed_moves
from grail.domain.generation import DomainResult, domain_prompt, generate_domain
from grail.pddl.fast_downward import PlanResult
from grail.pddl.validate import ValidationResult, parse_domain_text, parse_problem_text, validate_plan
from grail.stages.base import RunContext, StageResult
from grail.sim import maze_world
from grail.sim.replay import ReplaySimulator
from grail.symbols.grounding import GroundedSymbol, MotorPrimitive, save_symbols
from grail.symbols.induction import SymbolsOutcome
from grail.tasks.base import TaskFamily
from grail.templates import load_template


@dataclass
class DomainConfig:
    """The prompts and the repair budget of the domain loop (``conf/domain/``)."""

    prompt: str = MISSING
    repair_prompt: str = MISSING
    max_repairs: int = bounded(ge=0, le=20)
    normalize: bool = MISSING  # fix the free slips (fences, invisible characters, name, requirements) before a round
    lattice: str = bounded(choices=("turning_radius", "fixed"))  # a robot with no turn in place: cells its radius wide


@dataclass
class DomainOutcome:
    """The accepted domain, the task family's problems for it, and the validator's checked plans."""

    domain: DomainResult
    task: TaskFamily
    problems: list[str]
    reference: list[PlanResult]  # the validator's results on ``problems`` (optimal lengths)
    validations: list[ValidationResult | None]
    semantic: pd.DataFrame | None = None  # the semantic check of the accepted domain, when it was a gate
    symbols: list[GroundedSymbol] = field(default_factory=list)  # as the domain was written for (on its lattice)
    cell_size_m: float = 1.0  # the grid's cell: the configured one, or the turning radius (grail.domain.lattice)

    @property
    def instances(self) -> list[Any]:
        return self.task.instances

    @property
    def n_solved(self) -> int:
        return sum(1 for v in self.validations if v is not None and v.valid)


def check_plans(domain_text: str, problems: list[str], results: list[PlanResult]) -> list[ValidationResult | None]:
    """Every found plan replayed by the independent validator (None where no plan was found)."""
    domain = parse_domain_text(domain_text)
    return [validate_plan(domain, parse_problem_text(p), r.plan) if r.solved else None
            for p, r in zip(problems, results)]


def semantic_gates(ctx: RunContext, symbols: Sequence[GroundedSymbol], cell_size_m: float) -> list["SemanticGate"]:
    """The semantic gate of a domain, where the simulator can check its meaning (a task family it can
    drive, a simulator world, the check on); none otherwise."""
    checkable = (ctx.part("task").drivable and bool(ctx.cfg.execution.semantic_check)
                 and getattr(ctx.part("simulator"), "world_factory", None) is not None)
    return [SemanticGate.for_run(ctx, symbols, cell_size_m)] if checkable else []


@dataclass
class SemanticGate:
    """The simulator's semantic check as a gate of the domain loop: a domain whose actions do not do
    what the robot's primitives do is rejected, with each disagreement in words. Every effect counts:
    the robot's cell and heading against where the simulator's robot ended, and the rest of the world
    (cells opened or closed, anything static), which no motion of the robot changes
    (:mod:`grail.domain.effects`).

    The table of each domain checked is kept (``tables``): the execution stage reports the accepted
    domain's instead of driving the same primitives again.
    """

    primitives: dict[str, MotorPrimitive]  # PDDL action (the symbol's identifier) -> its motor primitive
    labels: dict[str, str]  # PDDL action -> symbol name
    drive: maze_world.DriveSettings
    tables: dict[str, pd.DataFrame] = field(default_factory=dict)  # domain text -> its semantic check

    @classmethod
    def for_symbols(cls, symbols: Sequence[GroundedSymbol], drive: maze_world.DriveSettings) -> "SemanticGate":
        """The gate of these symbols' primitives, driven as ``drive`` says."""
        moving = [s for s in symbols if s.primitive]  # the null action too: a domain that has it must agree
        return cls({s.identifier: s.primitive for s in moving}, {s.identifier: s.name for s in moving}, drive)

    @classmethod
    def for_run(cls, ctx: RunContext, symbols: Sequence[GroundedSymbol], cell_size_m: float | None = None
                ) -> "SemanticGate":
        cell_size_m = ctx.cfg.symbols.grounding.cell_size_m if cell_size_m is None else cell_size_m
        return cls.for_symbols(symbols, maze_world.drive_settings(ctx.cfg, cell_size_m,
                                                                  ctx.part("simulator").world_factory))

    def __call__(self, domain_text: str) -> str | None:
        domain = parse_domain_text(domain_text)
        actions = {a.name.lower() for a in domain.actions}
        named = sorted(a for a in self.primitives if a.lower() in actions)
        table = maze_world.semantic_check(domain_text, self.primitives, named, self.drive)
        self.tables[domain_text] = table
        lines = maze_world.disagreements(table, self.labels)
        world = probe(domain, domain_text, named, observed_moves(table))
        if not lines:
            return probe_feedback(world) if world else None
        return (f"The semantic check disagrees in {len(lines)} of {len(table)} cases, first: {lines[0]}\n"
                "The simulator drove each action's motor primitive once from the centre of a 3x3 maze (open, then "
                "with the cell it reached blocked); where the domain predicts something else:\n"
                + "\n".join(f"- {line}" for line in lines) + (f"\n{probe_feedback(world)}" if world else ""))


class DomainStage:
    name = "domain"
    config_key = "domain"
    schemas = {"domain": DomainConfig}
    needs = (SymbolsOutcome,)
    makes = DomainOutcome

    @staticmethod
    def check_parts(cfg: Any, parts: dict[str, Any]) -> None:
        """A simulated robot whose commands fit no grid is refused before anything is written or any LLM asked
        (a config check, as the twists' own: the lattice itself is read off the symbols, in ``run``)."""
        actuation, grounding = parts.get("actuation"), cfg.symbols.grounding
        if actuation is None or isinstance(parts.get("simulator"), ReplaySimulator) or "simulate" not in cfg.stages:
            return
        used = {name for name, seconds in actuation.time_per_action().items() if seconds > 0}
        fit_lattice({name: twist for name, twist in actuation.commands.items() if name in used},
                    grounding.cell_size_m, grounding.turn_angle_deg, cfg.domain.lattice, "its commands", cfg.simulator.robot)

    def check(self, ctx: RunContext) -> None:
        self.check_parts(ctx.cfg, ctx.parts)

    def run(self, ctx: RunContext) -> StageResult:
        cfg, grounding = ctx.cfg.domain, ctx.cfg.symbols.grounding
        symbols = ctx.get(SymbolsOutcome).symbols
        # before the domain prompt is sent: the grid the robot's motions fit, or the cause it fits none
        lattice = symbols_lattice(symbols, grounding.cell_size_m, grounding.turn_angle_deg, cfg.lattice,
                                  ctx.cfg.simulator.robot)
        symbols = on_lattice(symbols, lattice)
        task = fitted_task(ctx.part("task"), symbols, lattice)
        if "execution" in ctx.cfg.stages and ctx.cfg.execution.enabled:
            check_ground(task, lattice)
        prompt = domain_prompt(load_template(ctx.prompts_dir, cfg.prompt), load_template(ctx.prompts_dir, task.human_info),
                               symbols, task.domain_name)
        gates = semantic_gates(ctx, symbols, lattice.cell_size_m)
        result = generate_domain(ctx.part("client"), prompt, load_template(ctx.prompts_dir, cfg.repair_prompt), symbols,
                                 task, ctx.part("validator"), cfg.max_repairs, ctx.run_dir / "domain_attempts",
                                 ctx.progress, gates, cfg.normalize)
        problems = task.problems(result.domain_text)
        outcome = DomainOutcome(result, task, problems, result.plans, result.validations,
                                gates[0].tables.get(result.domain_text) if gates else None, symbols, lattice.cell_size_m)
        files = {"domain": ctx.run_dir / "domain.pddl", "action_map": ctx.run_dir / "action_map.json"}
        files["domain"].write_text(result.domain_text)
        files["action_map"].write_text(json.dumps(result.action_map, indent=2))
        if lattice.scaled:  # symbols.json keeps the steps as measured; these are the ones the domain was written for
            files["symbols_lattice"] = save_symbols(symbols, ctx.run_dir / "symbols_lattice.json")
        problem_dir = ctx.run_dir / "problems"
        problem_dir.mkdir(exist_ok=True)
        for name, instance, problem in zip(task.task_names(), task.instances, problems):
            (problem_dir / f"{name}.pddl").write_text(problem)
            (problem_dir / f"{name}.json").write_text(task.instance_json(instance))
        normalized = [step for attempt in result.attempts for step in attempt.normalized]
        metrics = {"domain_repairs": float(result.repairs), "tasks": float(len(problems)),
                   "tasks_solved_by_validator": float(outcome.n_solved), "domain_normalized_steps": float(len(normalized)),
                   "cell_size_m": float(lattice.cell_size_m)}
        summary = [lattice.describe(symbols) + "; the symbols on it: symbols_lattice.json"] if lattice.scaled else []
        summary.append(f"PDDL domain: actions {', '.join(sorted(result.action_map.values()))}; "
                       f"accepted after {result.repairs} repair round(s)")
        if result.attempts[-1].normalized:
            summary.append(f"  normalised before the check: {'; '.join(result.attempts[-1].normalized)}")
        summary += [f"  left out: '{name}': {reason}" for name, reason in result.left_out.items()]
        return StageResult(outcome, files, metrics, summary)


STAGE = DomainStage
