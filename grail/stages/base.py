"""The stage interface and the run context: the shape every step of the pipeline has.

A stage is a class with one method, ``run(ctx) -> StageResult``. The :class:`RunContext` holds
the run folder, the composed config, the parts built from it (LLM client, simulator, planner,
validator, task family, ...) and the typed results of the stages that ran before, so a stage
asks for what it needs by type (``ctx.get(SymbolsOutcome)``) and never by a metric name.
:func:`grail.pipeline.run` loops over the stages that ``conf/config.yaml`` lists in ``stages``,
and is the one place that logs, times and tracks them.

A new stage is one module under ``grail/stages/`` that defines ``STAGE`` (its class) and the
dataclass of its settings (``schemas``), plus the YAML file of the config group it reads, plus
its name in ``stages``; a module elsewhere on ``sys.path`` is named by its dotted path instead.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Protocol, TypeVar

from omegaconf import DictConfig

from grail.config.validation import apply_schema
from grail.errors import ConfigError
from grail.report.drawer import INLINE, FigureDrawer
from grail.stages import stage_names

T = TypeVar("T")


@dataclass
class StageResult:
    """What one stage gives back: files written, flat metrics for MLflow, summary lines, a typed payload,
    and the outcome gates its task failed (one line each; the run then ends with exit code 3)."""

    payload: Any
    files: dict[str, Path] = field(default_factory=dict)
    metrics: dict[str, float] = field(default_factory=dict)
    summary: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)


@dataclass
class RunContext:
    """Everything a stage may use: the run folder, the config, the built parts, earlier stages' payloads."""

    cfg: DictConfig
    run_dir: Path
    parts: dict[str, Any]
    timings: dict[str, float] = field(default_factory=dict)
    payloads: dict[type, Any] = field(default_factory=dict)
    figures: FigureDrawer = INLINE  # the pipeline's draws in a worker process beside the run

    @property
    def prompts_dir(self) -> Path:
        return Path(self.cfg.paths.prompts)

    @property
    def progress(self) -> bool:
        return bool(self.cfg.progress)

    def part(self, name: str) -> Any:
        """A part built from the config group ``name`` (``client`` is the ``llm`` group's)."""
        if self.parts.get(name) is None:
            raise ConfigError(f"{name}: this run has none configured, but a stage in 'stages' needs it; "
                              f"choose one, e.g. {name}=<option>")
        return self.parts[name]

    def get(self, kind: type[T]) -> T:
        """The payload of the earlier stage that produced a ``kind``."""
        if kind not in self.payloads:
            raise ConfigError(f"stages: a stage needs a {kind.__name__}, which no earlier stage produced; "
                              "list the stage that makes it before this one")
        return self.payloads[kind]

    def find(self, kind: type[T]) -> T | None:
        """The payload of ``kind`` if an earlier stage produced one, else None."""
        return self.payloads.get(kind)


class Stage(Protocol):
    """One step of the pipeline.

    ``needs`` are the payload types it reads from earlier stages and ``makes`` the one it returns:
    :func:`check_order` refuses a stage list in which a need comes later, before any work.
    ``check(ctx)``, where a stage has one, refuses parts it cannot work with, also before any work.
    ``schemas`` names the config groups it reads, each with the dataclass (types, bounds) its YAML
    values are checked against by :func:`apply_schemas`, before any work too.
    """

    name: ClassVar[str]
    config_key: ClassVar[str | None]  # the config group it reads; null or enabled=false there skips it
    schemas: ClassVar[dict[str, type]]  # config group -> its schema (empty: the stage reads parts only)
    needs: ClassVar[tuple[type, ...]]
    makes: ClassVar[type]

    def run(self, ctx: RunContext) -> StageResult:
        ...


def load_stage(name: str) -> type:
    """The stage class called ``name``: ``grail.stages.<name>.STAGE``, or a dotted path to a class of one's own."""
    module_name, attr = (name.rsplit(".", 1) if "." in name else (f"grail.stages.{name}", "STAGE"))
    try:
        module = importlib.import_module(module_name)
        return getattr(module, attr)
    except (ImportError, AttributeError) as exc:
        known = ", ".join(stage_names())
        why = f" ({type(exc).__name__}: {exc})" if "." in name else ""
        raise ConfigError(f"stages: {name!r} is not a stage{why}; choose from: {known} "
                          "(or a dotted path module.Class)") from None


def check_order(stages: list[type]) -> None:
    """Every payload a stage needs is made by a stage before it."""
    made: list[type] = []
    for stage in stages:
        for need in stage.needs:
            if need not in made:
                maker = f" (made by stage {_maker_name(need)})" if _maker_name(need) else ""
                raise ConfigError(f"stages: {stage.name!r} needs a {need.__name__}{maker}, which no earlier stage "
                                  f"makes; stages are {[s.name for s in stages]}")
        made.append(stage.makes)


def _maker_name(kind: type) -> str | None:
    for name in stage_names():
        stage = getattr(importlib.import_module(f"grail.stages.{name}"), "STAGE", None)
        if stage is not None and stage.makes is kind:
            return stage.name
    return None


def apply_schemas(stages: list[type], cfg: DictConfig) -> None:
    """Every config group the stages read, checked against the schema each stage declares (and typed)."""
    for stage in stages:
        for group, schema in getattr(stage, "schemas", {}).items():
            if cfg.get(group) is None:
                raise ConfigError(f"{group}: stage {stage.name!r} reads it, but this run has none configured; "
                                  f"choose one, e.g. {group}=<option>")
            apply_schema(cfg, group, schema)


def enabled(stage: type, cfg: DictConfig) -> bool:
    """A stage runs unless its config group is null or says ``enabled: false``."""
    key = getattr(stage, "config_key", None)
    if key is None:
        return True
    node = cfg.get(key)
    return node is not None and bool(node.get("enabled", True))
