"""Stage ``symbols``: transform, cluster, label, choose and ground (the paper's Sec. 4); the ARI is read here."""

from __future__ import annotations

from dataclasses import dataclass, field

import pandas as pd
from omegaconf import MISSING
from sklearn.metrics import adjusted_rand_score

from grail import trajectory
from grail.config.bounds import bounded
from grail.config.schemas import VSMAConfig
from grail.stages.base import RunContext, StageResult
from grail.stages.simulate import SimulationOutcome
from grail.symbols.induction import SymbolsOutcome, run_symbol_stage
from grail.symbols.regimes import regime_ari


@dataclass
class CandidatesConfig:
    policy: str = bounded(choices=("all", "sample"))
    sample_per_cluster: int = bounded(ge=1)
    prompt: str = MISSING
    max_tokens: int = bounded(gt=0)  # a 1-3 word phrase: the answer budget of one observation's answer
    rows_per_request: int = bounded(ge=1, le=500)  # observations one request labels (1: a prompt each)
    rows_prompt: str = MISSING  # the template of a request that labels several observations
    min_magnitude: float = bounded(ge=0)  # a velocity below this is "not moving" (prompt, meaning)
    active_fraction: float = bounded(gt=0, le=1)  # a channel moving this often appears in prompts


@dataclass
class GroundingConfig:
    cell_size_m: float = bounded(gt=0)
    turn_angle_deg: float = bounded(gt=0, le=360)
    still_duration_s: float = bounded(gt=0)


@dataclass
class SymbolsConfig:
    """The symbol stage's settings (``conf/symbols/``); ``vsma`` is chosen by the group symbols/vsma."""

    vsma: VSMAConfig = MISSING
    candidates: CandidatesConfig = field(default_factory=CandidatesConfig)
    grounding: GroundingConfig = field(default_factory=GroundingConfig)


class SymbolStage:
    name = "symbols"
    config_key = "symbols"
    schemas = {"symbols": SymbolsConfig}
    needs = (SimulationOutcome,)
    makes = SymbolsOutcome

    def run(self, ctx: RunContext) -> StageResult:
        table = ctx.get(SimulationOutcome).table
        stage = run_symbol_stage(table, ctx.part("transform"), ctx.part("clustering"), ctx.part("client"),
                                 ctx.cfg.symbols, ctx.prompts_dir, ctx.run_dir, ctx.cfg.seed, ctx.timings,
                                 ctx.figures)
        metrics = symbol_metrics(table, stage)
        return StageResult(stage, stage.files, metrics, summary_lines(stage, metrics))


def symbol_metrics(table: pd.DataFrame, stage: SymbolsOutcome) -> dict[str, float]:
    """The symbol stage's figures; the ARI is the only place the evaluation column is read."""
    labels = stage.clustering.labels
    truth = table[trajectory.EVAL_COLUMN]
    labelled = not truth.isna().all()  # a real robot's log may have no commanded actions

    def ari(predicted) -> float:
        return float(adjusted_rand_score(truth, predicted)) if labelled else float("nan")

    return {
        "n_clusters": stage.clustering.n_clusters,
        "noise_fraction": stage.clustering.noise_fraction,
        "ari": ari(labels),
        "dbcv": stage.clustering.relative_validity,
        "raw_n_clusters": stage.raw_clustering.n_clusters,
        "raw_noise_fraction": stage.raw_clustering.noise_fraction,
        "raw_ari": ari(stage.raw_clustering.labels),
        "n_symbols": len(stage.symbols),
        "found_clusters": stage.found_clusters,  # HDBSCAN's, before clusters of one motion and name merged
        "regime_ari": regime_ari(table, labels),  # against still / straight / arc / spin read off u and wz
        "n_observations": len(labels),
        "n_candidates": len(stage.candidates),
    }


def summary_lines(stage: SymbolsOutcome, m: dict[str, float]) -> list[str]:
    ari = f"{m['ari']:.3f}" if m["ari"] == m["ari"] else "n/a (no commanded actions in the log)"
    lines = [f"clusters: {m['n_clusters']:.0f}   noise: {m['noise_fraction']:.1%}   ARI vs commanded actions: {ari}"
             f"   (raw data: {m['raw_n_clusters']:.0f} clusters, {m['raw_noise_fraction']:.0%} noise)",
             f"regime-ARI vs still / straight / arc / spin read off u and wz: {m['regime_ari']:.3f}" + (
                 f"   ({m['found_clusters']:.0f} HDBSCAN clusters: those of one name and motion merged)"
                 if m["found_clusters"] > m["n_clusters"] else ""),
             "grounded action symbols:"]
    for s in stage.symbols:
        step = f"{s.primitive.duration_s:.2f} s = {s.primitive.step}" if s.primitive else ""
        lines.append(f"  [{s.cluster}] {s.name!r:<22} {s.meaning}" + (f"   (step: {step})" if step else ""))
    return lines


STAGE = SymbolStage
