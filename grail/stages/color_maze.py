"""Stage ``color_maze``: the paper's Fig. 11 experiment, GRAIL's re-use against Q-learning retraining.

Needs ``task=color_maze`` (``experiment=color_maze`` sets it and this stage list).
"""

from __future__ import annotations

from grail.errors import ConfigError
from grail.experiments.color_maze import ColorMazeOutcome, run_color_maze_experiment
from grail.stages.base import RunContext, StageResult
from grail.symbols.induction import SymbolsOutcome
from grail.tasks.color_maze import ColorMazeTask


class ColorMazeStage:
    name = "color_maze"
    config_key = "color_maze"
    needs = (SymbolsOutcome,)
    makes = ColorMazeOutcome

    def check(self, ctx: RunContext) -> None:
        if not isinstance(ctx.part("task"), ColorMazeTask):
            raise ConfigError("stages: color_maze needs task=color_maze (or use experiment=color_maze)")

    def run(self, ctx: RunContext) -> StageResult:
        task = ctx.part("task")
        result: ColorMazeOutcome = run_color_maze_experiment(
            ctx.get(SymbolsOutcome).symbols, ctx.part("client"), ctx.part("validator"), task, ctx.cfg.domain,
            ctx.cfg.color_maze, ctx.prompts_dir, ctx.run_dir, ctx.progress, ctx.figures)
        lines = ["colour maze (Fig. 11): the cost of learning and of adapting to 'keep to black'"]
        table = result.comparison[["side", "phase", "llm_requests", "planning_time_s", "episodes_mean",
                                   "env_steps_mean", "success_rate"]]
        lines += ["  " + line for line in table.round(2).to_string(index=False).splitlines()]
        return StageResult(result, result.files, result.metrics, lines)


STAGE = ColorMazeStage
