"""Stage ``symbols``: transform, cluster, label, choose and ground (the paper's Sec. 4); the ARI is read here."""

from __future__ import annotations

from dataclasses import dataclass, field

import pandas as pd
from omegaconf import MISSING, OmegaConf
from sklearn.metrics import adjusted_rand_score

from grail import trajectory
from grail.config.bounds import bounded
from grail.config.schemas import VSMAConfig
from grail.config.validation import build
from grail.infra.timing import timed
from grail.stages.base import RunContext, StageResult
from grail.stages.simulate import SimulationOutcome
from grail.symbols.cluster import check_clusterable
from grail.symbols.induction import SymbolsOutcome, run_symbol_stage
from grail.symbols.regimes import regime_ari
from grail.symbols.selection import Candidate, Choice, choose, grid
from grail.trajectory import method_view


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
class SearchConfig:
    """The unsupervised choice of k, min_cluster_fraction and epsilon (the criterion: grail/symbols/selection.py)."""

    enabled: bool = MISSING
    k: list[float] = bounded(non_empty=True, gt=0, le=1e6)  # transform gains tried (a transform without one: its own)
    min_cluster_fraction: list[float] = bounded(non_empty=True, gt=0, lt=1)
    cluster_selection_epsilon: list[float] = bounded(non_empty=True, ge=0)
    max_symbols: int = bounded(ge=1)  # a clustering with more clusters is not chosen
    sample_rows: int = bounded(ge=100)  # the candidates are judged on a random sample of at most this many rows
    resamples: int = bounded(ge=0)  # subsets of the sample whose clusterings give the stability
    resample_fraction: float = bounded(gt=0, lt=1)
    margin: float = bounded(ge=0, lt=1)  # the defaults' head start on the score


@dataclass
class SymbolsConfig:
    """The symbol stage's settings (``conf/symbols/``); ``vsma`` is chosen by the group symbols/vsma."""

    vsma: VSMAConfig = MISSING
    candidates: CandidatesConfig = field(default_factory=CandidatesConfig)
    grounding: GroundingConfig = field(default_factory=GroundingConfig)
    search: SearchConfig = field(default_factory=SearchConfig)


class SymbolStage:
    name = "symbols"
    config_key = "symbols"
    schemas = {"symbols": SymbolsConfig}
    needs = (SimulationOutcome,)
    makes = SymbolsOutcome

    def run(self, ctx: RunContext) -> StageResult:
        table = ctx.get(SimulationOutcome).table
        transform, clusterer, choice = ctx.part("transform"), ctx.part("clustering"), None
        if ctx.cfg.symbols.search.enabled:
            with timed(ctx.timings, "search"):
                transform, clusterer, choice = search_clustering(ctx, table, transform, clusterer)
        stage = run_symbol_stage(table, transform, clusterer, ctx.part("client"),
                                 ctx.cfg.symbols, ctx.prompts_dir, ctx.run_dir, ctx.cfg.seed, ctx.timings,
                                 ctx.figures)
        metrics = symbol_metrics(table, stage)
        files = dict(stage.files)
        if choice is not None:
            files["search"] = ctx.run_dir / "search.csv"
            choice.table().to_csv(files["search"], index=False)
            metrics.update(search_metrics(choice))
        return StageResult(stage, files, metrics, summary_lines(stage, metrics) + search_lines(choice))


def search_clustering(ctx: RunContext, table: pd.DataFrame, transform, clusterer) -> tuple[object, object, Choice]:
    """The transform and clusterer of the unsupervised choice (``symbols.search``), and the choice itself."""
    data = method_view(table)  # the search reads no evaluation column
    check_clusterable(data, transform.channels, clusterer)  # the same line as without the search, first
    search, cfg = ctx.cfg.symbols.search, ctx.cfg

    def transform_for(k: float | None):
        return transform if k is None or k == getattr(transform, "k", None) else build(
            OmegaConf.merge(cfg.transform, {"k": k}))

    def clusterer_for(c: Candidate):
        return clusterer if c.default else build(OmegaConf.merge(cfg.clustering, {
            "min_cluster_size": c.min_cluster_size, "min_cluster_fraction": c.min_cluster_fraction,
            "cluster_selection_epsilon": c.cluster_selection_epsilon}))

    params = clusterer.params
    default = Candidate(getattr(transform, "k", None), clusterer.min_cluster_fraction,
                        params["cluster_selection_epsilon"], params["min_cluster_size"])
    choice = choose(data, grid(default, search.k, search.min_cluster_fraction, search.cluster_selection_epsilon),
                    lambda k: transform_for(k)(data), clusterer_for, min_magnitude=cfg.symbols.candidates.min_magnitude,
                    max_symbols=search.max_symbols, sample_rows=search.sample_rows, resamples=search.resamples,
                    resample_fraction=search.resample_fraction, margin=search.margin, seed=cfg.seed)
    return transform_for(choice.chosen.candidate.k), clusterer_for(choice.chosen.candidate), choice


def search_metrics(choice: Choice) -> dict[str, float]:
    chosen = choice.chosen.candidate
    return {"search_score": choice.chosen.score, "search_default_score": choice.default.score,
            "search_motions": choice.chosen.motions, "search_candidates": len(choice.judged),
            "search_k": chosen.k if chosen.k is not None else float("nan"),
            "search_min_cluster_fraction": chosen.min_cluster_fraction,
            "search_cluster_selection_epsilon": chosen.cluster_selection_epsilon}


def search_lines(choice: Choice | None) -> list[str]:
    if choice is None:
        return []
    chosen, default = choice.chosen, choice.default
    what = "the defaults kept" if chosen.candidate.default else f"chose {chosen.candidate.overrides()}"

    def motions(n: int) -> str:
        return f"{n} motion{'' if n == 1 else 's'}"

    return [f"unsupervised choice (symbols.search): {what}: {chosen.clusters} clusters, {motions(chosen.motions)}, "
            f"score {chosen.score:.3f} (the defaults: {default.clusters} clusters, {motions(default.motions)}, "
            f"{default.score:.3f}); {len(choice.judged)} candidates on {choice.sample_rows:,} of {choice.rows:,} rows "
            f"in {choice.seconds:.1f} s (search.csv)"]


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
    fitted = stage.clustering.fitted
    if fitted is not None:
        lines.insert(1, f"HDBSCAN fitted on a sample of {len(fitted):,} of {len(stage.clustering.labels):,} rows "
                        "(clustering.max_fit_rows); the others assigned to its clusters by approximate_predict")
    for s in stage.symbols:
        step = f"{s.primitive.duration_s:.2f} s = {s.primitive.step}" if s.primitive else ""
        lines.append(f"  [{s.cluster}] {s.name!r:<22} {s.meaning}" + (f"   (step: {step})" if step else ""))
    return lines


STAGE = SymbolStage
