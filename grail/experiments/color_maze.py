"""The colour-maze experiment (the paper's Sec. 6 and Fig. 11): symbolic re-use against Q-learning retraining.

A colour maze has a green start, a blue goal, red impassable edge cells and every other cell white
or black, with a white and a black start-goal path (both checked by search). Two learners are
asked first to keep to white cells, then to keep to black cells instead:

- GRAIL: the domain prompt differs from the open/blocked maze's only in its human-provided part
  (``prompts/color_maze_info.txt``); the domain is written from the same grounded symbols, checked
  and repaired as usual (:mod:`grail.domain.generation`), Fast Downward plans every maze, the independent
  validator replays each plan, and the cells it passes are checked against the maze's own colours.
  Then the paper's inversion prompt is sent as a follow-up turn of the same conversation, and the
  edited domain plans the unchanged mazes, now on black cells. Adapting costs LLM requests,
  tokens and planning time, which are recorded.
- Q-learning (:mod:`grail.experiments.qlearning`): the same mazes and the same moves (the effects of
  GRAIL's own PDDL actions, read with the validator on an open probe grid), trained until its greedy
  policy reaches the goal on white cells; then retrained for black from that Q-table, and, for
  reference, trained for black from scratch. Adapting costs episodes and environment steps.

Everything is written under ``<run_dir>/color_maze/``: mazes, problems, both domains and the
inversion's diff, plans, per-seed results, learning curves, the comparison table and the figures.

One module on purpose (over 400 lines): one experiment, both sides and their comparison; the
colour mazes themselves are the task family :mod:`grail.tasks.color_maze`.
"""

from __future__ import annotations

import difflib
import json
import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from grail.domain.generation import check_domain, domain_prompt, generate_domain
from grail.pddl.parse import extract_pddl
from grail.errors import PlanningError
from grail.experiments import qlearning
from grail.report.figures import save_figure
from grail.report.drawer import INLINE, FigureDrawer
from grail.pddl.fast_downward import PlanResult
from grail.pddl.validate import (ValidationResult, declared_constants, parse_domain_text, parse_problem_text,
                                 successors, validate_plan)
from grail.symbols.grounding import GroundedSymbol
from grail.tasks.color_maze import (EDGE, GOAL, REQUIREMENTS, START, ColorMaze, ColorMazeTask, draw_color_maze,
                                    mazes_figure, off_colour, to_problem_pddl)
from grail.tasks.grid import DIRECTIONS, Cell, parse_cell_name
from grail.templates import load_template

log = logging.getLogger(__name__)


def move_effects(domain_text: str, keep_to: str) -> dict[str, dict[str, qlearning.Effect]]:
    """What each PDDL action does from each heading: (row offset, column offset, heading after).

    Read with the plan validator on an open 3x3 probe grid (every cell ``keep_to`` but the green
    centre and a blue corner), so the Q-learning agent moves exactly as GRAIL's actions do. An
    action that has no single outcome from some heading raises PlanningError.
    """
    domain = parse_domain_text(domain_text)
    name = str(domain.name)
    # sorted: the parser keeps actions in a set, and the agent's action order must not vary between runs
    names = sorted(str(a.name).lower() for a in domain.actions)
    effects: dict[str, dict[str, qlearning.Effect]] = {name: {} for name in names}
    for heading in DIRECTIONS:
        probe = ColorMaze([[keep_to, keep_to, keep_to], [keep_to, START, keep_to], [keep_to, keep_to, GOAL]], heading)
        problem = parse_problem_text(to_problem_pddl(probe, name, "probe", "(:types" in domain_text,
                                                     declared_constants(domain_text)))
        for action in effects:
            outcomes = {(_only(state, "at"), _only(state, "facing")) for _, state in successors(domain, problem, action)}
            if len(outcomes) != 1:
                raise PlanningError(f"action {action} facing {heading} has {len(outcomes)} outcomes on an open grid; "
                                    "Q-learning needs exactly one")
            (at, facing), = outcomes
            r, c = parse_cell_name(at)
            effects[action][heading] = (r - 1, c - 1, facing)
    return effects


def _only(state: frozenset[str], predicate: str) -> str:
    values = [atom[len(predicate) + 2:-1] for atom in state if atom.startswith(f"({predicate} ")]
    if len(values) != 1:
        raise PlanningError(f"the state has {len(values)} ({predicate} ...) atoms, not one")
    return values[0]


# -- the GRAIL side ---------------------------------------------------------------------------


class _Metered:
    """Counts the requests sent through it and their tokens (a cached answer counts its original tokens)."""

    def __init__(self, client: Any) -> None:
        self.client, self.requests, self.tokens, self.cached = client, 0, 0, 0

    def complete(self, messages: list[dict], sample_index: int = 0) -> Any:
        response = self.client.complete(messages, sample_index)
        self.requests += 1
        self.tokens += response.prompt_tokens + response.completion_tokens
        self.cached += int(response.cached)
        return response


@dataclass
class GrailPhase:
    """One requirement on the GRAIL side: the domain, its plans and checks, and what it cost."""

    keep_to: str
    domain_text: str
    plans: list[PlanResult]
    validations: list[ValidationResult | None]
    cells: list[list[Cell]]
    off_colour: list[list[Cell]]
    llm_requests: int
    llm_tokens: int
    llm_cached: int
    planning_time_s: float  # the planner's wall time summed over the mazes (final domain)
    wall_time_s: float  # the whole phase: LLM, checking, planning, validation

    @property
    def successes(self) -> list[bool]:
        """Per maze: solved, validated and on the right colour."""
        return [bool(v is not None and v.valid and not off) for v, off in zip(self.validations, self.off_colour)]


def _check_plans(task: ColorMazeTask, domain_text: str, problems: Sequence[str], plans: Sequence[PlanResult],
                 keep_to: str) -> tuple[list[ValidationResult | None], list[list[Cell]], list[list[Cell]]]:
    """Replay every plan with the independent validator and check its cells against the maze's colours."""
    domain = parse_domain_text(domain_text)
    validations, cells, wrong = [], [], []
    for maze, problem, plan in zip(task.instances, problems, plans):
        check = validate_plan(domain, parse_problem_text(problem), plan.plan) if plan.solved else None
        path = task.plan_cells(domain_text, problem, plan.plan) if check is not None and check.valid else []
        validations.append(check)
        cells.append(path)
        wrong.append(off_colour(maze, path, keep_to))
    return validations, cells, wrong


def _conversation(prompt: str, attempts: Sequence[Any], repair_template: str) -> list[dict]:
    """The domain conversation as generate_domain held it: the prompt, each reply and each repair request."""
    messages = [{"role": "user", "content": prompt}]
    for attempt in attempts:
        messages.append({"role": "assistant", "content": attempt.reply})
        if attempt.errors is not None:
            messages.append({"role": "user", "content": repair_template.format(errors=attempt.errors)})
    return messages


def run_grail_side(symbols: Sequence[GroundedSymbol], client: Any, validator: Any, task: ColorMazeTask,
                   domain_cfg: Any, invert_prompt: str, prompts_dir: str | Path, out_dir: Path,
                   progress: bool = False) -> tuple[GrailPhase, GrailPhase, dict[str, Path]]:
    """Generate the white domain from the symbols, then invert it with the follow-up prompt; plan and check both."""
    repair_template = load_template(prompts_dir, domain_cfg.repair_prompt)
    prompt = domain_prompt(load_template(prompts_dir, domain_cfg.prompt), load_template(prompts_dir, task.human_info),
                           symbols, task.domain_name)
    metered = _Metered(client)
    started = time.perf_counter()
    result = generate_domain(metered, prompt, repair_template, symbols, task, validator, domain_cfg.max_repairs,
                             out_dir / "domain_attempts", progress)
    white_problems = task.problems(result.domain_text)
    white = GrailPhase("white", result.domain_text, result.plans,
                       *_check_plans(task, result.domain_text, white_problems, result.plans, "white"),
                       metered.requests, metered.tokens, metered.cached,
                       sum(p.wall_time_s for p in result.plans), time.perf_counter() - started)

    metered = _Metered(client)
    started = time.perf_counter()
    invert = load_template(prompts_dir, invert_prompt)
    reply = metered.complete([*_conversation(prompt, result.attempts, repair_template),
                              {"role": "user", "content": invert}]).text
    (out_dir / "inversion_reply.txt").write_text(reply)
    inverted = extract_pddl(reply)
    black_problems = task.problems(inverted)
    errors, plans, _ = check_domain(inverted, black_problems, validator, symbols, task, progress)
    if errors is not None:
        raise PlanningError(f"the domain after the inversion prompt does not work: {errors.splitlines()[0]} "
                            f"(reply in {out_dir / 'inversion_reply.txt'})")
    black = GrailPhase("black", inverted, plans, *_check_plans(task, inverted, black_problems, plans, "black"),
                       metered.requests, metered.tokens, metered.cached,
                       sum(p.wall_time_s for p in plans), time.perf_counter() - started)
    files = _write_grail(out_dir, task.instances, white_problems, black_problems, white, black)
    return white, black, files


def _write_grail(out_dir: Path, mazes: Sequence[ColorMaze], white_problems: Sequence[str],
                 black_problems: Sequence[str], white: GrailPhase, black: GrailPhase) -> dict[str, Path]:
    files = {"color_domain_white": out_dir / "domain_white.pddl", "color_domain_black": out_dir / "domain_black.pddl",
             "color_inversion_diff": out_dir / "inversion.diff"}
    files["color_domain_white"].write_text(white.domain_text)
    files["color_domain_black"].write_text(black.domain_text)
    files["color_inversion_diff"].write_text("".join(_diff(white.domain_text, black.domain_text)))
    for sub in ("mazes", "problems", "plans"):
        (out_dir / sub).mkdir(exist_ok=True)
    for i, maze in enumerate(mazes):
        (out_dir / "mazes" / f"color{i:02d}.json").write_text(maze.to_json())
        (out_dir / "problems" / f"color{i:02d}.pddl").write_text(white_problems[i])
        if black_problems[i] != white_problems[i]:
            (out_dir / "problems" / f"color{i:02d}_black_domain.pddl").write_text(black_problems[i])
        for phase in (white, black):
            if phase.plans[i].solved:
                (out_dir / "plans" / f"color{i:02d}_{phase.keep_to}.plan").write_text("\n".join(phase.plans[i].plan) + "\n")
    return files


def _diff(before: str, after: str) -> list[str]:
    return list(difflib.unified_diff(before.splitlines(keepends=True), after.splitlines(keepends=True),
                                     "domain_white.pddl", "domain_black.pddl"))


def changed_lines(before: str, after: str) -> int:
    """How many lines of the domain the inversion changed (replaced lines counted once)."""
    lines = [line for line in _diff(before, after) if line[:1] in "+-" and line[:3] not in ("+++", "---")]
    return max(sum(1 for line in lines if line.startswith("+")), sum(1 for line in lines if line.startswith("-")))


# -- the Q-learning side ----------------------------------------------------------------------


def task_for(maze: ColorMaze, keep_to: str, effects: dict[str, dict[str, qlearning.Effect]]) -> qlearning.GridTask:
    """The maze as a Q-learning task: red cells are walls, cells of the other colour end the episode."""
    forbidden = next(c for c in REQUIREMENTS if c != keep_to)
    return qlearning.GridTask(maze.rows, maze.cols, maze.start, maze.start_facing, maze.goal, maze.cells_of(EDGE),
                              maze.cells_of(forbidden), tuple(effects), effects)


@dataclass
class QLearningRuns:
    """Per maze: the first training (white), the retraining from its Q-table (black) and black from scratch."""

    first: list[qlearning.Training] = field(default_factory=list)
    retrain: list[qlearning.Training] = field(default_factory=list)
    scratch: list[qlearning.Training] = field(default_factory=list)

    def cases(self) -> dict[str, tuple[str, list[qlearning.Training]]]:
        """Case name -> (the colour it keeps to, its trainings)."""
        return {"first": ("white", self.first), "retrain": ("black", self.retrain), "scratch": ("black", self.scratch)}


def run_qlearning_side(mazes: Sequence[ColorMaze], effects: dict[str, dict[str, qlearning.Effect]], settings: Any,
                       seed: int, progress: bool = False) -> QLearningRuns:
    """The three trainings on every maze; agent ``i`` explores with its own seeded stream.

    The retraining starts from the first training's Q-table; its exploration schedule restarts
    (``retrain_epsilon: restart``, so it differs from the from-scratch run only in that table) or
    goes on from where the first training left it (``continue``).
    """
    runs = QLearningRuns()
    for i, maze in enumerate(tqdm(mazes, desc="Q-learning", unit="maze", disable=not progress)):
        white, black = task_for(maze, "white", effects), task_for(maze, "black", effects)
        first = qlearning.train(white, settings, f"grail-q:{seed}:{i}:first")
        runs.first.append(first)
        epsilon = first.epsilon_end if settings.retrain_epsilon == "continue" else None
        runs.retrain.append(qlearning.train(black, settings, f"grail-q:{seed}:{i}:retrain", q0=first.q,
                                            epsilon_start=epsilon))
        runs.scratch.append(qlearning.train(black, settings, f"grail-q:{seed}:{i}:scratch"))
    return runs


# -- the experiment ---------------------------------------------------------------------------


@dataclass
class ColorMazeOutcome:
    mazes: list[ColorMaze]
    white: GrailPhase
    black: GrailPhase
    qlearning: QLearningRuns
    runs: pd.DataFrame  # one row per maze, side and case
    comparison: pd.DataFrame  # the cost of learning and of adapting, per side
    metrics: dict[str, float]
    files: dict[str, Path] = field(default_factory=dict)


def run_color_maze_experiment(symbols: Sequence[GroundedSymbol], client: Any, validator: Any, task: ColorMazeTask,
                              domain_cfg: Any, cm_cfg: Any, prompts_dir: str | Path, run_dir: Path,
                              progress: bool = False, figures: FigureDrawer = INLINE) -> ColorMazeOutcome:
    """The whole Fig. 11 experiment on the task's colour mazes; files under ``run_dir/color_maze``."""
    qlearning.check_settings(cm_cfg.qlearning)
    mazes = task.instances
    out_dir = Path(run_dir) / "color_maze"
    out_dir.mkdir(parents=True, exist_ok=True)
    white, black, files = run_grail_side(symbols, client, validator, task, domain_cfg, cm_cfg.invert_prompt, prompts_dir,
                                         out_dir, progress)
    effects = move_effects(white.domain_text, "white")
    (out_dir / "move_effects.json").write_text(json.dumps(effects, indent=2))
    q_runs = run_qlearning_side(mazes, effects, cm_cfg.qlearning, task.seed, progress)
    runs = runs_table(mazes, white, black, q_runs)
    comparison = comparison_table(white, black, q_runs)
    files.update({"color_move_effects": out_dir / "move_effects.json", "color_runs": out_dir / "runs.csv",
                  "color_learning_curves": out_dir / "learning_curves.csv",
                  "color_comparison": out_dir / "comparison.csv", "color_comparison_text": out_dir / "comparison.txt"})
    runs.to_csv(files["color_runs"], index=False)
    curves_table(q_runs).to_csv(files["color_learning_curves"], index=False)
    comparison.to_csv(files["color_comparison"], index=False)
    files["color_comparison_text"].write_text(comparison.round(3).to_string(index=False) + "\n")
    figures.draw_into(files, "fig11ad", paths_figure, mazes[0], white.cells[0], black.cells[0],
                      q_runs.first[0].greedy_cells, q_runs.retrain[0].greedy_cells,
                      path=out_dir / "fig11ad_paths.png")
    figures.draw_into(files, "fig11e", learning_figure, q_runs, path=out_dir / "fig11e_learning_curves.png")
    figures.draw_into(files, "color_mazes", mazes_figure, mazes, white.cells, black.cells, path=out_dir / "color_mazes.png")
    metrics = experiment_metrics(white, black, q_runs)
    log.info("colour maze: GRAIL adapted with %d LLM request(s); Q-learning retraining took %.0f episodes on "
             "average (first training %.0f, black from scratch %.0f)", black.llm_requests,
             metrics["color_q_retrain_episodes_mean"], metrics["color_q_first_episodes_mean"],
             metrics["color_q_scratch_episodes_mean"])
    return ColorMazeOutcome(list(mazes), white, black, q_runs, runs, comparison, metrics, files)


def runs_table(mazes: Sequence[ColorMaze], white: GrailPhase, black: GrailPhase, q_runs: QLearningRuns) -> pd.DataFrame:
    """One row per maze, side and case: success, path, colour check, and the cost of that case."""
    rows = []
    for phase, case in ((white, "original"), (black, "inverted")):
        for i, (plan, check, cells, wrong) in enumerate(zip(phase.plans, phase.validations, phase.cells, phase.off_colour)):
            rows.append({"maze": i, "side": "GRAIL", "case": case, "keep_to": phase.keep_to,
                         "success": bool(check is not None and check.valid and not wrong),
                         "plan_valid": bool(check is not None and check.valid), "off_colour_cells": len(wrong),
                         "path_cells": len(cells), "plan_length": len(plan.plan) if plan.solved else None,
                         "planning_time_s": plan.wall_time_s, "shortest_path_moves": mazes[i].path_length(phase.keep_to)})
    for case, (keep_to, trainings) in q_runs.cases().items():
        for i, t in enumerate(trainings):
            wrong = off_colour(mazes[i], t.greedy_cells, keep_to)
            rows.append({"maze": i, "side": "Q-learning", "case": case, "keep_to": keep_to,
                         "success": bool(t.success and not wrong), "greedy_outcome": t.greedy_outcome,
                         "off_colour_cells": len(wrong), "path_cells": len(t.greedy_cells), "episodes": t.episodes,
                         "env_steps": t.env_steps, "training_time_s": t.wall_time_s,
                         "shortest_path_moves": mazes[i].path_length(keep_to)})
    return pd.DataFrame(rows)


def curves_table(q_runs: QLearningRuns) -> pd.DataFrame:
    """Every training's learning curve (episode, return, steps, epsilon, greedy success), stacked."""
    parts = [t.curve.assign(maze=i, case=case) for case, (_, trainings) in q_runs.cases().items()
             for i, t in enumerate(trainings)]
    return pd.concat(parts, ignore_index=True)[["case", "maze", "episode", "return", "steps", "epsilon", "greedy_success"]]


def _spread(values: Sequence[float]) -> tuple[float, float]:
    """Mean and population standard deviation (ddof=0, as the rule-usage table)."""
    array = np.asarray(values, dtype=float)
    return float(array.mean()), float(array.std(ddof=0))


def comparison_table(white: GrailPhase, black: GrailPhase, q_runs: QLearningRuns) -> pd.DataFrame:
    """The cost of learning each requirement and of adapting to the inverted one, on each side."""
    rows = []
    for phase, label in ((white, "learn: keep to white"), (black, "adapt: keep to black (inversion prompt)")):
        rows.append({"side": "GRAIL", "phase": label, "llm_requests": phase.llm_requests, "llm_tokens": phase.llm_tokens,
                     "planning_time_s": phase.planning_time_s, "episodes_mean": 0.0, "episodes_sd": 0.0,
                     "env_steps_mean": 0.0, "env_steps_sd": 0.0, "wall_time_s": phase.wall_time_s,
                     "success_rate": float(np.mean(phase.successes))})
    labels = {"first": "learn: keep to white", "retrain": "adapt: keep to black (retrain from white Q-table)",
              "scratch": "reference: keep to black from scratch"}
    for case, (keep_to, trainings) in q_runs.cases().items():
        episodes, steps = _spread([t.episodes for t in trainings]), _spread([t.env_steps for t in trainings])
        rows.append({"side": "Q-learning", "phase": labels[case], "llm_requests": 0, "llm_tokens": 0,
                     "planning_time_s": 0.0, "episodes_mean": episodes[0], "episodes_sd": episodes[1],
                     "env_steps_mean": steps[0], "env_steps_sd": steps[1],
                     "wall_time_s": float(sum(t.wall_time_s for t in trainings)),
                     "success_rate": float(np.mean([t.success for t in trainings]))})
    return pd.DataFrame(rows)


def experiment_metrics(white: GrailPhase, black: GrailPhase, q_runs: QLearningRuns) -> dict[str, float]:
    """Flat metrics for MLflow (prefix ``color_``)."""
    metrics = {"color_mazes": float(len(white.plans)),
               "color_inversion_changed_lines": float(changed_lines(white.domain_text, black.domain_text))}
    for phase in (white, black):
        p = f"color_grail_{phase.keep_to}"
        lengths = [len(plan.plan) for plan, ok in zip(phase.plans, phase.successes) if ok]
        metrics.update({f"{p}_success_rate": float(np.mean(phase.successes)),
                        f"{p}_llm_requests": float(phase.llm_requests), f"{p}_llm_tokens": float(phase.llm_tokens), f"{p}_planning_time_s": phase.planning_time_s,
                        f"{p}_wall_time_s": phase.wall_time_s,
                        f"{p}_plan_length_mean": float(np.mean(lengths)) if lengths else float("nan")})
    for case, (_, trainings) in q_runs.cases().items():
        p = f"color_q_{case}"
        episodes, steps = _spread([t.episodes for t in trainings]), _spread([t.env_steps for t in trainings])
        metrics.update({f"{p}_episodes_mean": episodes[0], f"{p}_episodes_sd": episodes[1],
                        f"{p}_env_steps_mean": steps[0], f"{p}_env_steps_sd": steps[1],
                        f"{p}_success_rate": float(np.mean([t.success for t in trainings])),
                        f"{p}_wall_time_s": float(sum(t.wall_time_s for t in trainings))})
    first = metrics["color_q_first_episodes_mean"]
    metrics["color_q_retrain_over_first_episodes"] = metrics["color_q_retrain_episodes_mean"] / first
    metrics["color_q_retrain_over_scratch_episodes"] = (metrics["color_q_retrain_episodes_mean"]
                                                        / metrics["color_q_scratch_episodes_mean"])
    return metrics


# -- figures ----------------------------------------------------------------------------------


def paths_figure(maze: ColorMaze, grail_white: Sequence[Cell], grail_black: Sequence[Cell], q_white: Sequence[Cell],
                 q_black: Sequence[Cell], path: Path) -> Path:
    """Fig. 11 A-D: GRAIL's plans and the Q-learning greedy paths, keeping to white and then to black cells."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 8.4))
    axes = fig.subplots(2, 2)
    panels = ((grail_white, "A. GRAIL plan: keep to white"), (grail_black, "B. GRAIL after the inversion prompt: black"),
              (q_white, "C. Q-learning greedy path: white"), (q_black, "D. Q-learning after retraining: black"))
    for ax, (cells, title) in zip(axes.flat, panels):
        draw_color_maze(ax, maze, cells, title + ("" if cells else " (no path)"))
    return save_figure(fig, path)


def learning_figure(q_runs: QLearningRuns, path: Path, window: int = 25) -> Path:
    """Fig. 11 E: maze 0's learning curves (return per episode, moving mean) and episodes/steps to success over mazes."""
    styles = {"first": ("first training (white)", "tab:blue"), "retrain": ("retraining from it (black)", "tab:red"),
              "scratch": ("from scratch (black)", "tab:gray")}
    from matplotlib.figure import Figure

    fig = Figure(figsize=(14, 4.2))
    axes = fig.subplots(1, 3, gridspec_kw={"width_ratios": [2, 1, 1]})
    for case, (_, trainings) in q_runs.cases().items():
        label, colour = styles[case]
        curve = trainings[0].curve
        axes[0].plot(curve["episode"], curve["return"], color=colour, alpha=0.15, lw=0.6)
        axes[0].plot(curve["episode"], curve["return"].rolling(window, min_periods=1).mean(), color=colour, label=label)
        if trainings[0].success:
            axes[0].axvline(trainings[0].episodes, color=colour, ls="--", lw=0.8)
    axes[0].set_xlabel("episode")
    axes[0].set_ylabel(f"return (moving mean of {window})")
    axes[0].set_title("E. Q-learning on maze 0 (dashed: greedy policy succeeds)", fontsize=9)
    axes[0].legend(fontsize=8)
    axes[0].grid(alpha=0.3)
    for ax, attribute, name in ((axes[1], "episodes", "episodes to success"),
                                (axes[2], "env_steps", "environment steps to success")):
        for x, (case, (_, trainings)) in enumerate(q_runs.cases().items()):
            values = [getattr(t, attribute) for t in trainings]
            mean, sd = _spread(values)
            ax.bar(x, mean, yerr=sd, color=styles[case][1], alpha=0.6, capsize=4)
            ax.plot([x] * len(values), values, "k.", ms=5)
        ax.set_xticks(range(3), ["white", "black\nretrain", "black\nscratch"], fontsize=8)
        ax.set_title(f"{name}\n({len(q_runs.first)} mazes: mean, sd, each maze)", fontsize=9)
        ax.grid(alpha=0.3, axis="y")
    return save_figure(fig, path)
