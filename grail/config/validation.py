"""A composed config checked and built: types, missing values and bounds, each error in one line.

:func:`validate` runs before any folder is made (the command line and :func:`grail.pipeline.run`).
The parts' groups are typed as they are composed (their YAML names a schema of
:mod:`grail.config.schemas`); a node whose schema travels with its code (a task family's class,
a stage) is typed here, by :func:`apply_schema`, once the config says which code it is.
:func:`build` turns a checked node into its part (Hydra's instantiate).
"""

from __future__ import annotations

import dataclasses
import importlib
from typing import Any, Sequence

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import ConfigKeyError, MissingMandatoryValue, OmegaConfBaseException

from grail.config.bounds import check_bounds
from grail.config.resolvers import config_groups
from grail.config.schemas import GrailConfig
from grail.errors import ConfigError


def validate(cfg: DictConfig) -> Any:
    """Types, missing values and bounds of a composed config; returns the typed config object.

    The top-level values are typed by :class:`grail.config.schemas.GrailConfig`, and a node whose
    ``_target_`` class declares a ``schema`` dataclass (a task family) by that schema; the typed
    nodes take the place of the composed ones, as composing with the schema would have done.
    """
    _apply_root_schema(cfg)
    for key in list(cfg.keys()):
        schema = _target_schema(cfg, str(key))
        if schema is not None:
            apply_schema(cfg, str(key), schema)
    try:
        typed = OmegaConf.to_object(cfg)
    except MissingMandatoryValue as exc:
        raise ConfigError(f"{exc.full_key}: no value given; set it, e.g. {exc.full_key}=...") from None
    except OmegaConfBaseException as exc:
        raise ConfigError(one_line(exc)) from None
    check_bounds(typed)
    return typed


def refuse_unknown_groups(cfg: DictConfig, declared: list[str]) -> None:
    """A top-level key that is not a value of :class:`GrailConfig`, a config group of ``conf/`` or a group
    ``declared`` by a stage (``+foo=1``: Hydra's ``+`` adds any key), which no part of the run would read."""
    known = [*config_groups(), *(g for g in declared if g not in config_groups()),
             *(f.name for f in dataclasses.fields(GrailConfig))]
    for key in cfg.keys():
        if key not in known:
            raise ConfigError(unknown_key(key, known))


def unknown_key(key: str, known: Sequence[str] = ()) -> str:
    """The one line for a key no schema declares, with the keys that would be valid."""
    parent, _, leaf = key.rpartition(".")
    valid = f"; the keys{' of ' + parent if parent else ''} are: {', '.join(known)}" if known else ""
    return f"{key}: unknown key{' in ' + parent if parent else ''} (is '{leaf}' misspelt?){valid}"


def apply_schema(cfg: DictConfig, key: str, schema: type) -> None:
    """Check ``cfg[key]`` against a schema dataclass (unknown keys, types, missing values, bounds) and
    put the typed node in its place (unless ``cfg`` is read-only: then it is only checked)."""
    resolved = _merged(schema, _resolved(cfg, key), key)
    try:
        check_bounds(OmegaConf.to_object(resolved), key)
    except MissingMandatoryValue as exc:
        raise ConfigError(_node_error(exc, key)) from None
    if not OmegaConf.is_readonly(cfg):
        cfg[key] = _merged(schema, cfg[key], key)  # interpolations kept: they resolve against the whole config


def _apply_root_schema(cfg: DictConfig) -> None:
    """The top-level values (``stages``, ``seed``, ``paths``, ...) typed by :class:`GrailConfig`."""
    names = [f.name for f in dataclasses.fields(GrailConfig)]
    try:
        typed = OmegaConf.merge(OmegaConf.structured(GrailConfig), OmegaConf.masked_copy(cfg, [n for n in names
                                                                                          if n in cfg]))
        check_bounds(OmegaConf.to_object(typed))
    except OmegaConfBaseException as exc:
        raise ConfigError(_node_error(exc, "")) from None
    if not OmegaConf.is_readonly(cfg):
        for name in names:
            cfg[name] = typed[name]


def _target_schema(cfg: DictConfig, key: str) -> type | None:
    """The ``schema`` declared by the class that an untyped node's ``_target_`` names, if any."""
    node = cfg._get_node(key)
    if not isinstance(node, DictConfig) or node._is_missing() or node._is_none() or OmegaConf.get_type(node) is not dict:
        return None
    target = node.get("_target_")
    if not isinstance(target, str):
        return None
    module, _, name = target.rpartition(".")
    try:
        found = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError, ValueError) as exc:
        raise ConfigError(f"{key}._target_={target!r}: no such class ({type(exc).__name__}: {exc})") from None
    schema = getattr(found, "schema", None)
    return schema if dataclasses.is_dataclass(schema) else None


def _resolved(cfg: DictConfig, key: str) -> Any:
    try:
        return OmegaConf.to_container(cfg[key], resolve=True)
    except OmegaConfBaseException as exc:
        raise ConfigError(_node_error(exc, key)) from None


def _merged(schema: type, node: Any, key: str) -> DictConfig:
    try:
        return OmegaConf.merge(OmegaConf.structured(schema), node)
    except OmegaConfBaseException as exc:
        raise ConfigError(_node_error(exc, key)) from None


def _node_error(exc: OmegaConfBaseException, key: str) -> str:
    """One line for an error in the node ``key``: the full key, the value and what was expected."""
    inner = str(getattr(exc, "full_key", "") or "")
    full = ".".join(part for part in (key, inner) if part)
    if isinstance(exc, MissingMandatoryValue):
        return f"{full}: no value given; set it, e.g. {full}=..."
    if isinstance(exc, ConfigKeyError) and "not in" in str(exc):
        return unknown_key(full)
    value = getattr(exc, "value", None)
    first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
    return f"{full}={value}: {first}" if value is not None else f"{full}: {first}"


def one_line(exc: BaseException) -> str:
    """An OmegaConf/Hydra error as one line: the key, the value and what was expected."""
    text = str(exc).strip()
    full_key = getattr(exc, "full_key", None)
    first = text.splitlines()[0] if text else type(exc).__name__
    if full_key and full_key not in first:
        return f"{full_key}: {first}"
    return first


def build(node: Any) -> Any:
    """``hydra.utils.instantiate``, with a GrailError raised by a constructor passed on as itself
    (Hydra wraps it in a multi-line InstantiationException)."""
    from hydra.errors import InstantiationException
    from hydra.utils import instantiate

    from grail.errors import GrailError

    try:
        return instantiate(node)
    except InstantiationException as exc:
        if isinstance(exc.__cause__, GrailError):
            raise exc.__cause__ from None
        raise
