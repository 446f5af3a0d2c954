"""Stage ``simulate``: run the actuation sequence in the simulator (or replay a log) into the odometry table."""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from grail import trajectory
from grail.stages.base import RunContext, StageResult


@dataclass
class SimulationOutcome:
    """The 13-value odometry table (plus the commanded action, for evaluation only)."""

    table: pd.DataFrame


class SimulateStage:
    name = "simulate"
    config_key = "simulator"
    needs: tuple[type, ...] = ()
    makes = SimulationOutcome

    def run(self, ctx: RunContext) -> StageResult:
        simulator = ctx.part("simulator")
        table = simulator.run(ctx.part("actuation"))
        files = {"trajectory": trajectory.save(table, ctx.run_dir / "trajectory.parquet")}
        report = getattr(simulator, "log_report", None)  # a replayed log: its measured rate, jitter, labels
        if report is None:
            return StageResult(SimulationOutcome(table), files)
        files["log_report"] = report.write(ctx.run_dir / "log_report.json")
        return StageResult(SimulationOutcome(table), files, report.metrics(), [report.line()])


STAGE = SimulateStage
