"""Orders the stages. ``run(cfg, run_dir)`` is the whole pipeline without the command line.

Every part is built from config (``grail.config.build``, Hydra's instantiate) before any file is written, so
a value that a constructor rejects stops the run with nothing half-written. MLflow is only
touched here, through :class:`grail.tracking.MLflowTracker`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf
from sklearn.metrics import adjusted_rand_score

from grail import trajectory
from grail.config import build, validate
from grail.analysis.stage import run_analysis_stage
from grail.experiments.color_maze import run_color_maze_experiment
from grail.pddl.genplan import GeneralizedPlanner, run_genplan_stage
from grail.pddl.stage import run_domain_stage
from grail.report.html import write_report
from grail.sim import maze_world
from grail.sim.execution import run_execution_stage
from grail.symbols.grounding import GroundedSymbol
from grail.symbols.stage import run_symbol_stage
from grail.timing import timed
from grail.tracking import flatten

log = logging.getLogger(__name__)


@dataclass
class RunResult:
    run_dir: Path
    metrics: dict[str, float]
    symbols: list[GroundedSymbol]
    tracking_link: str
    objective: float
    files: dict[str, Path] = field(default_factory=dict)
    domain: Any = None  # DomainStageResult, when the domain stage ran
    execution: Any = None  # ExecutionStageResult, when plans were driven
    analysis: Any = None  # AnalysisStageResult, when the optimization ran
    color_maze: Any = None  # ColorMazeResult, for experiment=color_maze
    genplan: Any = None  # GenplanStageResult, for planner=generalized


def run(cfg: DictConfig, run_dir: Path) -> RunResult:
    """Simulate, then find and ground the action symbols; log everything to MLflow."""
    validate(cfg)
    run_dir = Path(run_dir)
    simulator = build(cfg.simulator)
    actuation = build(cfg.actuation)
    transform = build(cfg.transform)
    clusterer = build(cfg.clustering)
    client = build(cfg.llm)
    tracker = build(cfg.tracking)
    planner = build(cfg.planner) if cfg.planner is not None else None
    # Fast Downward validates domains and replans ablations; a generalized planner carries its own.
    fast_downward = getattr(planner, "validator", planner)

    run_dir.mkdir(parents=True, exist_ok=True)
    resolved = OmegaConf.to_container(cfg, resolve=True)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(resolved))
    tracker.start(flatten(resolved), tags={"run_dir": str(run_dir)})
    timings: dict[str, float] = {}
    try:
        with timed(timings, "simulate"):
            table = simulator.run(actuation)
        files = {"trajectory": trajectory.save(table, run_dir / "trajectory.parquet")}
        with timed(timings, "symbols"):
            stage = run_symbol_stage(table, transform, clusterer, client, cfg.symbols, cfg.paths.prompts,
                                     run_dir, cfg.seed, timings)
        files.update(stage.files)
        metrics = _symbol_metrics(table, stage)
        domain_stage = execution = analysis = color = genplan = None
        if cfg.color_maze is not None:
            with timed(timings, "color_maze"):
                color = run_color_maze_experiment(stage.symbols, client, fast_downward, cfg.color_maze,
                                                  cfg.paths.prompts, run_dir, cfg.progress)
            files.update(color.files)
            metrics.update(color.metrics)
        if cfg.domain is not None:
            with timed(timings, "domain_and_validation"):
                domain_stage = run_domain_stage(stage.symbols, client, cfg.domain, fast_downward,
                                                cfg.paths.prompts, run_dir, cfg.progress)
            files.update(domain_stage.files)
            files["fig6d"] = _mazes_figure(domain_stage, run_dir)
            metrics.update(_domain_metrics(domain_stage))
            plans = [p.plan if v is not None and v.valid else None
                     for p, v in zip(domain_stage.plans, domain_stage.validations)]
            if isinstance(planner, GeneralizedPlanner):
                with timed(timings, "generalized_planner"):
                    genplan = run_genplan_stage(domain_stage.domain.domain_text, domain_stage.problems,
                                                domain_stage.plans, client, planner, cfg.paths.prompts, run_dir,
                                                cfg.progress)
                files.update({f"genplan_{k}": v for k, v in genplan.files.items()})
                metrics.update(genplan.metrics)
                plans = genplan.plans  # the generalized planner's plans feed usage and execution
            if cfg.analysis is not None and cfg.analysis.enabled:
                with timed(timings, "analysis"):
                    analysis = run_analysis_stage(
                        domain_stage.domain.domain_text, domain_stage.problems, domain_stage.plans,
                        fast_downward, cfg.analysis, cfg.objective, run_dir, cfg.progress,
                        task_names=[f"maze{i:03d}" for i in range(1, len(domain_stage.problems) + 1)])
                files.update({f"analysis_{k}": v for k, v in analysis.files.items()})
                metrics.update(analysis.metrics)
            if cfg.execution is not None and cfg.execution.enabled:
                with timed(timings, "execution"):
                    execution = run_execution_stage(
                        domain_stage.domain.domain_text, domain_stage.mazes, plans, stage.symbols,
                        domain_stage.domain.action_map, cfg.execution, _sim_kwargs(cfg, simulator), run_dir,
                        cfg.progress)
                files.update(execution.files)
                metrics.update(_execution_metrics(execution))
        metrics.update({f"llm_{k}": float(v) for k, v in client.stats().items()})
        metrics.update({f"time_{k}_s": v for k, v in timings.items()})
        result = RunResult(run_dir, metrics, stage.symbols, tracker.link, metrics[cfg.sweep_metric], files,
                           domain_stage, execution, analysis, color, genplan)
        files["report"] = write_report(run_dir, (run_dir / "config.yaml").read_text(), metrics, tracker.link,
                                       summary(result))
        tracker.log_metrics(metrics)
        tracker.log_artifacts(run_dir)
        tracker.end("FINISHED")
    except BaseException:
        try:
            tracker.log_artifacts(run_dir)  # every attempt made so far stays inspectable
        finally:
            tracker.end("FAILED")
        raise
    return result


def _sim_kwargs(cfg: DictConfig, simulator: Any) -> dict[str, Any]:
    """What plan execution shares with the data-collection simulator and the grounding."""
    return {"cell_size_m": cfg.symbols.grounding.cell_size_m, "rate_hz": cfg.simulator.rate_hz,
            "robot": cfg.simulator.robot, "physics_hz": cfg.simulator.physics_hz,
            "world_factory": simulator.world_factory}


def _mazes_figure(domain_stage: Any, run_dir: Path) -> Path:
    """Fig. 6D: every maze with its start, goal and validated solution path."""
    cells = [maze_world.plan_cells(domain_stage.domain.domain_text, m, p.plan) if v is not None and v.valid else []
             for m, p, v in zip(domain_stage.mazes, domain_stage.plans, domain_stage.validations)]
    return maze_world.paths_grid_figure(domain_stage.mazes, cells, run_dir / "fig6d_mazes.png")


def _domain_metrics(domain_stage: Any) -> dict[str, float]:
    lengths = [len(p.plan) for p, v in zip(domain_stage.plans, domain_stage.validations) if v is not None and v.valid]
    metrics = {"domain_repairs": domain_stage.domain.repairs, "mazes": len(domain_stage.mazes),
               "mazes_solved_valid": domain_stage.n_solved,
               "mazes_unsolved": sum(1 for p in domain_stage.plans if not p.solved),
               "plan_length_mean": sum(lengths) / len(lengths) if lengths else float("nan")}
    for action, row in domain_stage.usage.iterrows():
        metrics[f"usage_{str(action).replace(' ', '_')}_total"] = float(row["total"])
    return metrics


def _execution_metrics(execution: Any) -> dict[str, float]:
    metrics = {"execution_success_rate": execution.success_rate,
               "execution_mazes": float(len(execution.table))}
    metrics.update({f"semantic_agreement_{a}": v for a, v in execution.agreement.items()})
    return metrics


def _symbol_metrics(table: Any, stage: Any) -> dict[str, float]:
    """The symbol stage's figures; the ARI is the only place the evaluation column is read."""
    labels = stage.clustering.labels
    truth = table[trajectory.EVAL_COLUMN]
    labelled = not truth.isna().all()  # a real robot's log may have no commanded actions

    def ari(predicted: Any) -> float:
        return float(adjusted_rand_score(truth, predicted)) if labelled else float("nan")

    metrics = {
        "n_clusters": stage.clustering.n_clusters,
        "noise_fraction": stage.clustering.noise_fraction,
        "ari": ari(labels),
        "dbcv": stage.clustering.relative_validity,
        "raw_n_clusters": stage.raw_clustering.n_clusters,
        "raw_noise_fraction": stage.raw_clustering.noise_fraction,
        "raw_ari": ari(stage.raw_clustering.labels),
        "n_symbols": len(stage.symbols),
        "n_observations": len(labels),
        "n_candidates": len(stage.candidates),
    }
    return metrics


def summary(result: RunResult) -> str:
    """The end-of-run summary printed in the terminal."""
    m = result.metrics
    lines = [
        "",
        "GRAIL run finished",
        f"  clusters: {m['n_clusters']:.0f}   noise: {m['noise_fraction']:.1%}   ARI vs commanded actions: "
        + (f"{m['ari']:.3f}" if m["ari"] == m["ari"] else "n/a (no commanded actions in the log)") +
        f"   (raw data: {m['raw_n_clusters']:.0f} clusters, {m['raw_noise_fraction']:.0%} noise)",
        "  grounded action symbols:",
    ]
    for s in result.symbols:
        step = f"{s.primitive.duration_s:.2f} s = {s.primitive.step}" if s.primitive else ""
        lines.append(f"    [{s.cluster}] {s.name!r:<22} {s.meaning}" + (f"   (step: {step})" if step else ""))
    if result.domain is not None:
        d = result.domain
        lines.append(f"  PDDL domain: actions {', '.join(sorted(d.domain.action_map.values()))}; "
                     f"accepted after {d.domain.repairs} repair round(s)")
        lines.append(f"  mazes: {d.n_solved}/{len(d.mazes)} solved by Fast Downward with validated plans, "
                     f"mean plan length {m['plan_length_mean']:.2f}")
        usage, by = (result.genplan.usage, "the generalized planner") if result.genplan else (d.usage, "Fast Downward")
        if result.genplan is not None:
            g = m
            lines.append(f"  generalized planner: accepted after {g['genplan_debug_rounds']:.0f} debug round(s); "
                         f"{g['genplan_valid']:.0f}/{g['genplan_problems']:.0f} valid plans, "
                         f"{g['genplan_optimal_fraction']:.0%} of optimal length, "
                         f"at most {g['genplan_excess_steps_max']:.0f} extra steps")
        lines.append(f"  rule usage (Fig. 9), plans by {by}:")
        lines += ["    " + line for line in usage.round(2).to_string().splitlines()]
    if result.analysis is not None:
        a = result.analysis
        lines.append("  rule ranking (Fig. 10B):")
        lines += ["    " + line for line in a.ranking.round(1).to_string(index=False).splitlines()]
        pruned = ", ".join(a.pruning.pruned) or "nothing"
        lines.append(f"  pruning: removed {pruned}")
    if result.color_maze is not None:
        lines.append("  colour maze (Fig. 11): the cost of learning and of adapting to 'keep to black'")
        table = result.color_maze.comparison[["side", "phase", "llm_requests", "planning_time_s", "episodes_mean",
                                              "env_steps_mean", "success_rate"]]
        lines += ["    " + line for line in table.round(2).to_string(index=False).splitlines()]
    if result.execution is not None:
        e = result.execution
        agree = ", ".join(f"{a} {v:.0%}" for a, v in sorted(e.agreement.items()))
        lines.append(f"  simulation: semantic agreement {agree or 'not checked'}; robot reached the goal in "
                     f"{int(e.table['success'].sum()) if len(e.table) else 0}/{len(e.table)} driven mazes")
    lines += [
        f"  LLM: {m.get('llm_calls', 0):.0f} calls, {m.get('llm_cache_hits', 0):.0f} cache hits, "
        f"{m.get('llm_prompt_tokens', 0) + m.get('llm_completion_tokens', 0):.0f} tokens, "
        f"${m.get('llm_cost_usd', 0):.4f}",
        f"  run folder: {result.run_dir}",
        f"  MLflow: {result.tracking_link}   (make ui)",
    ]
    return "\n".join(lines)
