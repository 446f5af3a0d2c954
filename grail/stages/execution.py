"""Stage ``execution``: the semantic check of every action, then the robot drives the plans in simulation.

Its outcome gate (``gates.goals_reached``) fails the run when a driven maze does not end at its goal.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from omegaconf import MISSING

from grail.config.bounds import bounded
from grail.errors import ConfigError
from grail.sim.execution import ExecutionOutcome, primitives_by_action, run_execution_stage
from grail.sim.maze_world import drive_settings, turns_in_place
from grail.stages.base import RunContext, StageResult
from grail.stages.domain import DomainOutcome
from grail.stages.plan import PlanOutcome
from grail.symbols.induction import SymbolsOutcome
from grail.tasks.grid import cell_name


@dataclass
class ExecutionConfig:
    """How the robot drives the plans in simulation (``conf/execution/``)."""

    enabled: bool = MISSING
    mazes: int = bounded(ge=0)  # how many of the mazes the robot drives (in parallel)
    physics_hz: int = bounded(gt=0, le=10000)  # physics steps per second while driving (a multiple of rate_hz)
    correction: bool = MISSING  # closed-loop heading/centre correction between steps (no turn: forward only)
    semantic_check: bool = MISSING
    workers: int = bounded(ge=0, le=256)  # 0 = one per core


class ExecutionStage:
    name = "execution"
    config_key = "execution"
    schemas = {"execution": ExecutionConfig}
    needs = (SymbolsOutcome, DomainOutcome, PlanOutcome)
    makes = ExecutionOutcome

    def check(self, ctx: RunContext) -> None:
        if not ctx.part("task").drivable:
            raise ConfigError(f"stages: execution drives open/blocked mazes, and {ctx.cfg.task._target_} makes "
                              "other tasks; remove execution from stages or choose task=maze")

    def run(self, ctx: RunContext) -> StageResult:
        cfg, outcome = ctx.cfg, ctx.get(DomainOutcome)
        drive = drive_settings(cfg, outcome.cell_size_m, ctx.part("simulator").world_factory)
        result: ExecutionOutcome = run_execution_stage(
            outcome.domain.domain_text, outcome.instances, ctx.get(PlanOutcome).plans,
            outcome.symbols, outcome.domain.action_map, cfg.execution, drive, ctx.run_dir,
            ctx.progress, outcome.semantic, ctx.figures)
        metrics = {"execution_success_rate": result.success_rate, "execution_mazes": float(len(result.table))}
        metrics.update({f"semantic_agreement_{a}": v for a, v in result.agreement.items()})
        agree = ", ".join(f"{a} {v:.0%}" for a, v in sorted(result.agreement.items()))
        reached = int(result.table["success"].sum()) if len(result.table) else 0
        lines = [f"simulation: semantic agreement {agree or 'not checked'}; robot reached the goal in "
                 f"{reached}/{len(result.table)} driven mazes"]
        if cfg.execution.correction and len(result.table) and not turns_in_place(
                primitives_by_action(outcome.symbols, outcome.domain.action_map)):
            lines.append("  correction between steps: forward to the cell centre only, no turn (the robot has no "
                         "turn in place)")
        return StageResult(result, result.files, metrics, lines, failed=goal_failures(result, cfg.gates))


def goal_failures(result: ExecutionOutcome, gates: Any) -> list[str]:
    """The gate line when a driven maze did not end at its goal (the first one named), else none."""
    missed = result.table[~result.table["success"].astype(bool)] if len(result.table) else result.table
    if gates is None or not gates.goals_reached or not len(missed):
        return []
    first = missed.iloc[0]
    how = " after entering a blocked cell" if first["entered_blocked"] else ""
    return [f"the robot reached the goal in {len(result.table) - len(missed)}/{len(result.table)} driven mazes "
            f"(maze {first['maze']} ended in {cell_name(first['final_cell'])}{how}, its goal is "
            f"{cell_name(first['goal_cell'])})"]


STAGE = ExecutionStage
