"""Stage ``execution``: the semantic check of every action, then the robot drives the plans in simulation."""

from __future__ import annotations

from grail.errors import ConfigError
from grail.sim.execution import ExecutionOutcome, run_execution_stage
from grail.stages.base import RunContext, StageResult
from grail.stages.domain import DomainOutcome
from grail.stages.plan import PlanOutcome
from grail.symbols.induction import SymbolsOutcome
from grail.tasks.maze import MazeTask


class ExecutionStage:
    name = "execution"
    config_key = "execution"
    needs = (SymbolsOutcome, DomainOutcome, PlanOutcome)
    makes = ExecutionOutcome

    def check(self, ctx: RunContext) -> None:
        if not isinstance(ctx.part("task"), MazeTask):
            raise ConfigError(f"stages: execution drives open/blocked mazes, and {ctx.cfg.task._target_} makes "
                              "other tasks; remove execution from stages or choose task=maze")

    def run(self, ctx: RunContext) -> StageResult:
        cfg, outcome = ctx.cfg, ctx.get(DomainOutcome)
        simulator = ctx.part("simulator")
        sim_kwargs = {"cell_size_m": cfg.symbols.grounding.cell_size_m, "rate_hz": cfg.simulator.rate_hz,
                      "robot": cfg.simulator.robot, "physics_hz": cfg.execution.physics_hz,
                      "world_factory": simulator.world_factory}
        result: ExecutionOutcome = run_execution_stage(
            outcome.domain.domain_text, outcome.instances, ctx.get(PlanOutcome).plans,
            ctx.get(SymbolsOutcome).symbols, outcome.domain.action_map, cfg.execution, sim_kwargs, ctx.run_dir,
            ctx.progress, outcome.semantic, ctx.figures)
        metrics = {"execution_success_rate": result.success_rate, "execution_mazes": float(len(result.table))}
        metrics.update({f"semantic_agreement_{a}": v for a, v in result.agreement.items()})
        agree = ", ".join(f"{a} {v:.0%}" for a, v in sorted(result.agreement.items()))
        reached = int(result.table["success"].sum()) if len(result.table) else 0
        lines = [f"simulation: semantic agreement {agree or 'not checked'}; robot reached the goal in "
                 f"{reached}/{len(result.table)} driven mazes"]
        return StageResult(result, result.files, metrics, lines)


STAGE = ExecutionStage
