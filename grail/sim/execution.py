"""The execution stage: the simulated robot checks the domain's meaning and drives the plans.

Two checks close the loop between the symbols and the physics: each PDDL action's motor
primitive is executed from every grid heading and compared with what the action predicts
(semantic agreement), and the validated plans are driven through PyBullet mazes. Mazes run in
parallel processes (one PyBullet client each).
"""

from __future__ import annotations

import logging
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import pandas as pd
from tqdm import tqdm

from grail.tasks.maze import Maze
from grail.sim import maze_world
from grail.report.drawer import INLINE, FigureDrawer
from grail.symbols.grounding import GroundedSymbol, MotorPrimitive

log = logging.getLogger(__name__)


@dataclass
class ExecutionOutcome:
    agreement: dict[str, float]
    semantic: pd.DataFrame | None
    results: list[maze_world.ExecutionResult | None]
    table: pd.DataFrame
    files: dict[str, Path] = field(default_factory=dict)

    @property
    def success_rate(self) -> float:
        done = [r for r in self.results if r is not None]
        return sum(r.success for r in done) / len(done) if done else float("nan")


def primitives_by_action(symbols: Sequence[GroundedSymbol], action_map: dict[str, str]) -> dict[str, MotorPrimitive]:
    """PDDL action name → the motor primitive of the symbol it was written for."""
    by_name = {s.name: s for s in symbols}
    return {action: by_name[name].primitive for name, action in action_map.items() if by_name[name].primitive}


def _drive(args: tuple) -> maze_world.ExecutionResult:
    return maze_world.execute_plan(*args)


def run_execution_stage(domain_text: str, mazes: Sequence[Maze], plans: Sequence[Sequence[str] | None],
                        symbols: Sequence[GroundedSymbol], action_map: dict[str, str], exec_cfg: Any,
                        drive: maze_world.DriveSettings, run_dir: Path, progress: bool = False,
                        semantic: pd.DataFrame | None = None, figures: FigureDrawer = INLINE) -> ExecutionOutcome:
    """Semantic check, then drive up to ``exec_cfg.mazes`` plans; writes tables and figures.

    ``semantic`` is the accepted domain's check when the domain loop already ran it (as a gate):
    it is reported, not driven again.
    """
    primitives = primitives_by_action(symbols, action_map)
    files: dict[str, Path] = {}
    agreement = {}
    if exec_cfg.semantic_check:
        if semantic is None:
            semantic = maze_world.semantic_check(domain_text, primitives, sorted(primitives), drive)
        agreement = maze_world.agreement(semantic)
        files["semantic"] = run_dir / "semantic_check.csv"
        semantic.to_csv(files["semantic"], index=False)
    chosen = [i for i, p in enumerate(plans) if p is not None][: exec_cfg.mazes]
    jobs = [(mazes[i], list(plans[i]), primitives, drive, exec_cfg.correction) for i in chosen]
    results: list[maze_world.ExecutionResult | None] = [None] * len(plans)
    if jobs:
        import os

        workers = exec_cfg.workers or os.cpu_count() or 1
        with ProcessPoolExecutor(max_workers=min(workers, len(jobs))) as pool:
            driven = tqdm(pool.map(_drive, jobs), total=len(jobs), desc="drive mazes", unit="maze", disable=not progress)
            for result, i in zip(driven, chosen):  # the bar first: zip exhausts it, so it ends at 100%
                results[i] = result
    rows = [{"maze": i + 1, "success": r.success, "final_cell": r.final_cell, "goal_cell": mazes[i].goal,
             "entered_blocked": r.entered_blocked, "touched_wall": r.touched_wall, "steps": len(r.steps)}
            for i, r in enumerate(results) if r is not None]
    table = pd.DataFrame(rows)
    files["execution"] = run_dir / "execution.csv"
    table.to_csv(files["execution"], index=False)
    if chosen:
        first = chosen[0]
        figures.draw_into(files, "fig6c", maze_world.path_figure, mazes[first], results[first],
                          path=run_dir / "fig6c_driven_path.png")
    return ExecutionOutcome(agreement, semantic, results, table, files)
