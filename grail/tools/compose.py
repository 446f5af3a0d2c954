"""The app's config composed as ``grail`` composes it, for tools that build single parts (nothing is run)."""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache
from typing import Any

from grail.config import REPO_ROOT

PROMPTS = REPO_ROOT / "prompts"


def compose(*overrides: str) -> Any:
    """The resolved config for these command-line overrides."""
    from hydra import compose as hydra_compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from grail.config import CONF_DIR, register_configs

    register_configs()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return hydra_compose(config_name="config", overrides=list(overrides))


@lru_cache(maxsize=1)
def _validator() -> Any:
    from grail.config import build

    return build(compose()["validator"])


def fast_downward(**values: Any) -> Any:
    """The validator (Fast Downward) as the config builds it, ``values`` in place of the YAML's: for
    code that plans outside a run (tests, benchmarks); its constructor states no value of its own."""
    return replace(_validator(), **values)


@lru_cache(maxsize=4)
def drive(*overrides: str) -> Any:
    """How a run of the config (with these overrides) drives its mazes on the configured cell
    (:func:`grail.sim.maze_world.drive_settings`): for code that drives outside a run (tests, drills)."""
    from grail.config import build
    from grail.sim.maze_world import drive_settings

    cfg = compose(*overrides)
    return drive_settings(cfg, cfg.symbols.grounding.cell_size_m, build(cfg.simulator).world_factory)


@lru_cache(maxsize=1)
def _offline() -> Any:
    from grail.config import build

    return build(compose()["llm"]["offline"]).settings


def offline_settings(**values: Any) -> Any:
    """The offline responder's settings as ``conf/llm/offline.yaml`` gives them, ``values`` in place of the
    YAML's: for code that asks the responder outside a run (the fault server, tests)."""
    return replace(_offline(), **values)
