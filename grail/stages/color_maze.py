"""Stage ``color_maze``: the paper's Fig. 11 experiment, GRAIL's re-use against Q-learning retraining.

Needs ``task=color_maze`` (``experiment=color_maze`` sets it and this stage list).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from omegaconf import MISSING

from grail.config.bounds import bounded
from grail.errors import ConfigError
from grail.experiments.color_maze import ColorMazeOutcome, run_color_maze_experiment
from grail.stages.base import RunContext, StageResult
from grail.stages.domain import DomainConfig
from grail.symbols.induction import SymbolsOutcome
from grail.tasks.color_maze import ColorMazeTask


@dataclass
class QLearningConfig:
    alpha: float = bounded(gt=0, le=1)  # learning rate
    gamma: float = bounded(ge=0, lt=1)  # discount factor
    epsilon_start: float = bounded(ge=0, le=1)  # epsilon-greedy: exploration share of the first episode
    epsilon_min: float = bounded(ge=0, le=1)
    epsilon_decay: float = bounded(gt=0, le=1)  # epsilon is multiplied by this after every episode
    retrain_epsilon: str = bounded(choices=("restart", "continue"))  # the retraining's schedule
    reward_step: float = bounded(le=0)  # every step that lands on an allowed cell
    reward_goal: float = bounded(gt=0)  # reaching the blue cell (ends the episode)
    reward_forbidden: float = bounded(le=0)  # entering a cell of the wrong colour (ends the episode)
    reward_wall: float = bounded(le=0)  # a move into a red edge cell: the robot stays where it is
    max_episodes: int = bounded(ge=1)  # per training; a training that never succeeds stops here
    max_steps: int = bounded(ge=1)  # per episode and per greedy check


@dataclass
class ColorMazeConfig:
    """The Fig. 11 experiment (grail/experiments/color_maze.py, ``conf/color_maze/``)."""

    invert_prompt: str = MISSING
    qlearning: QLearningConfig = field(default_factory=QLearningConfig)


class ColorMazeStage:
    name = "color_maze"
    config_key = "color_maze"
    schemas = {"color_maze": ColorMazeConfig, "domain": DomainConfig}  # the domain loop's prompts and repairs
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
