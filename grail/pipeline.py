"""Runs the stages that the config lists. ``run(cfg, run_dir)`` is the whole pipeline without the command line.

Every part is built from config (``grail.config.build``, Hydra's instantiate) before any file is
written, so a value that a constructor rejects stops the run with nothing half-written. Then the
stages of ``cfg.stages`` run in order (:mod:`grail.stages.base`); this loop is the one place that
times them, collects their files, metrics and summary lines, and tracks the run in MLflow.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from omegaconf import DictConfig, OmegaConf

from grail.config import build, validate
from grail.config.validation import refuse_unknown_groups
from grail.errors import GrailError, TaskFailed
from grail.report.drawer import FigureDrawer
from grail.stages.base import RunContext, StageResult, apply_schemas, check_order, enabled, load_stage
from grail.infra.timing import timed
from grail.tracking.tracker import flatten, hydra_sweep_job

log = logging.getLogger(__name__)
T = TypeVar("T")

# config group -> name of the part in the run context (the LLM group builds the client)
PARTS: dict[str, str] = {"simulator": "simulator", "actuation": "actuation", "transform": "transform",
                         "clustering": "clustering", "llm": "client", "tracking": "tracker", "task": "task",
                         "validator": "validator", "planner": "planner"}


@dataclass
class RunResult:
    """What a run produced: per stage its typed result, and everything flattened for trackers and sweepers."""

    run_dir: Path
    stages: dict[str, StageResult]
    metrics: dict[str, float]
    files: dict[str, Path]
    tracking_link: str
    objective: float

    def payload(self, kind: type[T]) -> T | None:
        """The payload of type ``kind`` (e.g. ``SymbolsOutcome``), or None when no stage made one."""
        return next((r.payload for r in self.stages.values() if isinstance(r.payload, kind)), None)

    @property
    def symbols(self) -> list[Any]:
        from grail.symbols.induction import SymbolsOutcome

        stage = self.payload(SymbolsOutcome)
        return stage.symbols if stage is not None else []


def stage_classes(cfg: DictConfig) -> list[type]:
    """The stage classes ``cfg.stages`` names, in order, that the config enables (their order and the
    settings they read checked)."""
    stages = [stage for stage in (load_stage(str(name)) for name in cfg.stages) if enabled(stage, cfg)]
    check_order(stages)
    apply_schemas(stages, cfg)
    refuse_unknown_groups(cfg, [group for stage in stages for group in getattr(stage, "schemas", {})])
    return stages


def build_parts(cfg: DictConfig) -> dict[str, Any]:
    """Every configured part, built before any file is written."""
    return {name: build(cfg[group]) if cfg.get(group) is not None else None for group, name in PARTS.items()}


def run(cfg: DictConfig, run_dir: Path) -> RunResult:
    """Run the configured stages in order; log everything to MLflow."""
    validate(cfg)
    run_dir = Path(run_dir)
    stages = [stage() for stage in stage_classes(cfg)]
    parts = build_parts(cfg)
    tracker, client = parts["tracker"], parts["client"]
    ctx = RunContext(cfg, run_dir, parts, figures=FigureDrawer(background=True, enabled=cfg.figures))
    for stage in stages:
        if hasattr(stage, "check"):
            stage.check(ctx)  # parts a stage cannot work with stop the run before any work

    run_dir.mkdir(parents=True, exist_ok=True)
    ctx.figures.start()  # the figure worker imports matplotlib on the other core while the stages run
    resolved = OmegaConf.to_container(cfg, resolve=True)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(resolved))
    # returns at once: a child process imports MLflow and opens the run beside the first stages
    tracker.start(flatten(resolved), {"run_dir": str(run_dir)})
    results: dict[str, StageResult] = {}
    try:
        for stage in stages:
            with timed(ctx.timings, stage.name):
                result = stage.run(ctx)
            results[stage.name] = result
            log.info("stage %s done in %.2f s", stage.name, ctx.timings[stage.name])
            ctx.payloads[type(result.payload)] = result.payload
            tracker.poll()  # a tracking store that failed to open stops the run here, not at the end
        tracker.poll(wait=True)
        metrics = {k: v for r in results.values() for k, v in r.metrics.items()}
        metrics.update({f"llm_{k}": float(v) for k, v in client.stats().items()})
        metrics.update({f"time_{k}_s": v for k, v in ctx.timings.items()})
        metrics["gates_failed"] = float(sum(len(r.failed) for r in results.values()))
        files = {k: v for r in results.values() for k, v in r.files.items()}
        result = RunResult(run_dir, results, metrics, files, tracker.link, metrics.get(cfg.sweep_metric, float("nan")))
        from grail.run_report import write_report

        with timed(ctx.timings, "report"):
            ctx.figures.finish()  # the report embeds every figure
            files["report"] = write_report(run_dir, (run_dir / "config.yaml").read_text(), metrics, tracker.link,
                                           summary(result))
        tracker.log_metrics(metrics)
        tracker.log_artifacts(run_dir)
        failed = failures(result)
        if failed:  # everything is written and recorded; the run is FAILED and the command exits 3
            more = f" (and {len(failed) - 1} more: see the summary)" if len(failed) > 1 else ""
            raise TaskFailed(f"the task failed: {failed[0]}{more}", summary(result))
        tracker.end("FINISHED")
    except BaseException as failure:
        ctx.figures.close()  # a figure being drawn is finished, the ones waiting are dropped
        try:  # when no run was opened (its error raised already) these record nothing
            try:
                if not isinstance(failure, TaskFailed):  # (a failed task's artifacts are logged already)
                    tracker.log_artifacts(run_dir)  # every attempt made so far stays inspectable
            finally:
                tracker.end("KILLED" if isinstance(failure, KeyboardInterrupt) else "FAILED")  # (as MLflow's own)
        except GrailError as unrecorded:  # the run's own end (its error, a Ctrl-C) is what the command reports
            log.warning("%s", unrecorded)
        raise
    finally:
        ctx.figures.close(keep=hydra_sweep_job() is not None)  # a sweep job's process may run the next job
    return result


def failures(result: RunResult) -> list[str]:
    """The outcome gates the run's task failed, one line each, in stage order (empty: the task succeeded)."""
    return [f"{name}: {line}" for name, stage in result.stages.items() for line in stage.failed]


def summary(result: RunResult) -> str:
    """The end-of-run summary printed in the terminal: each stage's lines, the failed gates, then the run's own."""
    m = result.metrics
    drawn = any(Path(path).suffix == ".png" for path in result.files.values())
    report = "every figure and table on one page" if drawn else "every table on one page; figures=false: none drawn"
    failed = failures(result)
    lines = ["", "GRAIL run finished" + (f": the task FAILED {len(failed)} outcome gate(s)" if failed else "")]
    for stage in result.stages.values():
        lines += ["  " + line for line in stage.summary]
    lines += [f"  FAILED {line}" for line in failed]
    lines += [
        f"  LLM: {m.get('llm_calls', 0):.0f} calls, {m.get('llm_cache_hits', 0):.0f} cache hits, "
        f"{m.get('llm_prompt_tokens', 0) + m.get('llm_completion_tokens', 0):.0f} tokens, "
        f"${m.get('llm_cost_usd', 0):.4f}",
        f"  run folder: {result.run_dir}   (report.html: {report})",
        f"  MLflow: {result.tracking_link}",
    ]
    return "\n".join(lines)
