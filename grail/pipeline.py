"""Orders the stages. ``run(cfg, run_dir)`` is the whole pipeline without the command line.

Every part is built from config with ``hydra.utils.instantiate`` before any file is written, so
a value that a constructor rejects stops the run with nothing half-written. MLflow is only
touched here, through :class:`grail.tracking.MLflowTracker`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf
from sklearn.metrics import adjusted_rand_score

from grail import trajectory
from grail.config import validate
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


def run(cfg: DictConfig, run_dir: Path) -> RunResult:
    """Simulate, then find and ground the action symbols; log everything to MLflow."""
    validate(cfg)
    run_dir = Path(run_dir)
    simulator = instantiate(cfg.simulator)
    actuation = instantiate(cfg.actuation)
    transform = instantiate(cfg.transform)
    clusterer = instantiate(cfg.clustering)
    client = instantiate(cfg.llm)
    tracker = instantiate(cfg.tracking)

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
        metrics = _symbol_metrics(table, stage, client.stats())
        metrics.update({f"time_{k}_s": v for k, v in timings.items()})
        tracker.log_metrics(metrics)
        tracker.log_artifacts(run_dir)
        tracker.end("FINISHED")
    except BaseException:
        tracker.end("FAILED")
        raise
    objective = metrics[{"ari": "ari", "dbcv": "dbcv", "n_clusters": "n_clusters"}[cfg.objective]]
    return RunResult(run_dir, metrics, stage.symbols, tracker.link, objective, files)


def _symbol_metrics(table: Any, stage: Any, llm_stats: dict[str, float]) -> dict[str, float]:
    """The symbol stage's figures; the ARI is the only place the evaluation column is read."""
    labels = stage.clustering.labels
    metrics = {
        "n_clusters": stage.clustering.n_clusters,
        "noise_fraction": stage.clustering.noise_fraction,
        "ari": float(adjusted_rand_score(table[trajectory.EVAL_COLUMN], labels)),
        "dbcv": stage.clustering.relative_validity,
        "raw_n_clusters": stage.raw_clustering.n_clusters,
        "raw_noise_fraction": stage.raw_clustering.noise_fraction,
        "raw_ari": float(adjusted_rand_score(table[trajectory.EVAL_COLUMN], stage.raw_clustering.labels)),
        "n_symbols": len(stage.symbols),
        "n_observations": len(labels),
        "n_candidates": len(stage.candidates),
    }
    metrics.update({f"llm_{k}": float(v) for k, v in llm_stats.items()})
    return metrics


def summary(result: RunResult) -> str:
    """The end-of-run summary printed in the terminal."""
    m = result.metrics
    lines = [
        "",
        "GRAIL run finished",
        f"  clusters: {m['n_clusters']:.0f}   noise: {m['noise_fraction']:.1%}   ARI vs commanded actions: {m['ari']:.3f}"
        f"   (raw data: {m['raw_n_clusters']:.0f} clusters, {m['raw_noise_fraction']:.0%} noise)",
        "  grounded action symbols:",
    ]
    for s in result.symbols:
        step = f"{s.primitive.duration_s:.2f} s = {s.primitive.step}" if s.primitive else ""
        lines.append(f"    [{s.cluster}] {s.name!r:<22} {s.meaning}" + (f"   (step: {step})" if step else ""))
    lines += [
        f"  LLM: {m.get('llm_calls', 0):.0f} calls, {m.get('llm_cache_hits', 0):.0f} cache hits, "
        f"{m.get('llm_prompt_tokens', 0) + m.get('llm_completion_tokens', 0):.0f} tokens, "
        f"${m.get('llm_cost_usd', 0):.4f}",
        f"  run folder: {result.run_dir}",
        f"  MLflow: {result.tracking_link}   (make ui)",
    ]
    return "\n".join(lines)
