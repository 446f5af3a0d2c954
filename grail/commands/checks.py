"""The checks of a composed config before anything is written: keys no schema declares, values,
the parts' constructors and what the machine must offer. Both the command's up-front check and
the Hydra callback that checks a run's own composition call :func:`check_config`."""

from __future__ import annotations

import dataclasses
import logging
import os

from omegaconf import DictConfig, OmegaConf

from grail.config import build, validate
from grail.config.validation import unknown_key
from grail.errors import ConfigError


def check_config(cfg: DictConfig, environment: bool = True) -> None:
    """Check a composed config (without its ``hydra`` node): values, the parts' constructors and,
    with ``environment``, what the machine must offer; raise ConfigError on the first problem."""
    refuse_unknown_keys(cfg)
    validate(cfg)
    _check_parts(cfg)
    if environment:
        _check_environment(cfg)


def refuse_unknown_keys(node: DictConfig, path: str = "") -> None:
    """A key that no schema declares (``+foo=1``, ``+transform.foo=1``: Hydra's ``+`` adds any key),
    which the run would ignore or fail on halfway; mappings of free keys (``actuation.commands``) take any."""
    schema = OmegaConf.get_type(node)
    known = [f.name for f in dataclasses.fields(schema)] if dataclasses.is_dataclass(schema) else None
    for key in node.keys():
        full = f"{path}.{key}" if path else str(key)
        if known is not None and key not in known:
            raise ConfigError(unknown_key(full, [k for k in known if not k.startswith("_")]))
        if OmegaConf.is_missing(node, key) or OmegaConf.is_interpolation(node, key):
            continue  # (an interpolated node is checked where it is written)
        child = node[key]
        if isinstance(child, DictConfig):
            refuse_unknown_keys(child, full)


def _check_environment(cfg: DictConfig) -> None:
    """What the machine must offer before a run starts: a writable outputs folder with room,
    a reachable run store, and the API key a real provider needs (its name, never its value)."""
    from pathlib import Path

    from grail.tracking.tracker import check_writable

    check_writable(Path(cfg.paths.outputs), "paths.outputs")
    build(cfg.tracking).check()
    from grail.llm.cache import check_store

    check_store(cfg.llm.get("store", "disk"), cfg.llm.get("redis_url"))  # a shared Redis store must answer now
    key_env = cfg.llm.get("api_key_env")
    if key_env and not os.environ.get(key_env) and not cfg.llm.get("api_key_optional"):
        raise ConfigError(f"llm.api_key_env: the environment variable {key_env} is not set; "
                          f"export it with the API key of {cfg.llm.model}")
    if cfg.llm.get("api_base") and cfg.llm.get("offline") is None:  # a server that is down: one line now
        from grail.llm.endpoint import check_model, check_reachable

        check_reachable(cfg.llm.api_base)
        check_model(cfg.llm.api_base, str(cfg.llm.model), os.environ.get(key_env) if key_env else None)


def _check_parts(cfg: DictConfig) -> None:
    """Build the parts whose constructors check relations between values, or their input files;
    check that every stage in ``stages`` exists and comes after the stages it needs, and what a stage
    checks of those parts (``check_parts``: e.g. a robot whose commands fit no maze grid)."""
    from grail.pipeline import stage_classes

    stages = stage_classes(cfg)
    logging.disable(logging.WARNING)  # what the parts say as they are built, the run's own build says again
    try:  # a replay simulator reads and checks its log here
        parts = {name: build(cfg[name]) for name in ("actuation", "simulator")}
    finally:
        logging.disable(logging.NOTSET)
    for stage in stages:
        if hasattr(stage, "check_parts"):
            stage.check_parts(cfg, parts)
