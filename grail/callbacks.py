"""Hydra callbacks. :class:`MLflowSweepCallback` gives every multirun one MLflow parent run.

It runs in the process that starts the sweep (before and after all jobs, whatever the launcher),
so the parent exists before any job starts; the jobs attach to it through the sweep folder (see
:mod:`grail.tracking`). Creating it first also creates a SQLite store's schema once, before
parallel jobs could race to do it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.experimental.callback import Callback
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf


def swept_keys(config: DictConfig) -> list[str]:
    """The keys a multirun varies: sweep overrides (``k=1,3``, ``interval(...)``) and sweeper params."""
    overrides = [str(o) for o in config.hydra.overrides.task]
    keys = [o.get_key_element() for o in OverridesParser.create().parse_overrides(overrides) if o.is_sweep_override()]
    params = OmegaConf.select(config, "hydra.sweeper.params")
    keys += [str(k) for k in (params or {}) if str(k) not in keys]
    return keys


def _sweep_dir(config: DictConfig) -> Path:
    return Path(str(config.hydra.sweep.dir)).resolve()


class MLflowSweepCallback(Callback):
    """Open a parent MLflow run when a multirun starts; summarise and close it when it ends."""

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        tracker = instantiate(config.tracking)
        keys = swept_keys(config)
        params = {
            "sweeper": str(OmegaConf.select(config, "hydra.sweeper._target_")),
            "launcher": str(OmegaConf.select(config, "hydra.launcher._target_")),
            "sweep_metric": str(config.sweep_metric),
            "swept": ",".join(keys),
            "overrides": " ".join(str(o) for o in config.hydra.overrides.task)[:500],
        }
        tracker.start_sweep(_sweep_dir(config), params, keys)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        instantiate(config.tracking).end_sweep(_sweep_dir(config), str(config.sweep_metric))
