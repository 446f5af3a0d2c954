"""A composed config checked and built: types, missing values and bounds, each error in one line.

:func:`validate` runs before any folder is made (the command line and :func:`grail.pipeline.run`);
:func:`build` turns a checked node into its part (Hydra's instantiate).
"""

from __future__ import annotations

from typing import Any

from omegaconf import OmegaConf

from grail.config.bounds import check_bounds
from grail.errors import ConfigError


def validate(cfg: Any) -> Any:
    """Types, missing values and bounds of a composed config; returns the typed config object."""
    from omegaconf.errors import MissingMandatoryValue, OmegaConfBaseException

    try:
        typed = OmegaConf.to_object(cfg)
    except MissingMandatoryValue as exc:
        raise ConfigError(f"{exc.full_key}: no value given; set it, e.g. {exc.full_key}=...") from None
    except OmegaConfBaseException as exc:
        raise ConfigError(one_line(exc)) from None
    check_bounds(typed)
    return typed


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
