"""Valid ranges, declared next to a schema's field and checked before any work starts.

A bound is written once, on the field it constrains (``rate_hz: float = bounded(gt=0, le=1000)``);
:func:`check_bounds` walks a typed config and the error names the full key, the bad value and
the valid range.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import field
from typing import Any

from omegaconf import MISSING

from grail.errors import ConfigError


def bounded(default: Any = MISSING, *, gt: float | None = None, ge: float | None = None, le: float | None = None,
            lt: float | None = None, choices: tuple[Any, ...] | None = None, subset_of: tuple[Any, ...] | None = None,
            non_empty: bool = False) -> Any:
    """A dataclass field with a declared valid range; its value comes from YAML unless ``default`` is given."""
    meta = {k: v for k, v in dict(gt=gt, ge=ge, le=le, lt=lt, choices=choices, subset_of=subset_of,
                                  non_empty=non_empty).items() if v is not None and v is not False}
    if isinstance(default, (list, dict)):
        return field(default_factory=lambda: type(default)(default), metadata=meta)
    return field(default=default, metadata=meta)


def _violation(value: Any, meta: dict[str, Any]) -> str | None:
    """The valid range as text when ``value`` breaks it, else None."""
    if value is None:
        return None
    if "choices" in meta and value not in meta["choices"]:
        return "choose one of: " + ", ".join(map(str, meta["choices"]))
    if meta.get("non_empty") and len(value) == 0:
        return "must not be empty"
    if "subset_of" in meta:
        bad = [v for v in value if v not in meta["subset_of"]]
        if bad:
            return f"{bad[0]!r} is not one of: " + ", ".join(meta["subset_of"])
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if isinstance(value, float) and not math.isfinite(value):
            return "must be a finite number"
        for op, text, ok in (("gt", ">", lambda a, b: a > b), ("ge", ">=", lambda a, b: a >= b),
                             ("lt", "<", lambda a, b: a < b), ("le", "<=", lambda a, b: a <= b)):
            if op in meta and not ok(value, meta[op]):
                return f"must be {text} {meta[op]}"
    return None


def check_bounds(node: Any, path: str = "") -> None:
    """Walk a config object (dataclasses from ``OmegaConf.to_object``) and raise on the first bad value."""
    if dataclasses.is_dataclass(node):
        for f in dataclasses.fields(node):
            value = getattr(node, f.name)
            key = f"{path}.{f.name}" if path else f.name
            problem = _violation(value, dict(f.metadata))
            if problem:
                shown = value if not isinstance(value, str) else repr(value)
                raise ConfigError(f"{key}={shown}: {problem}")
            if isinstance(value, list):  # a list's numeric bounds hold for each of its values
                each = {op: v for op, v in f.metadata.items() if op in ("gt", "ge", "lt", "le")}
                for i, item in enumerate(value):
                    problem = _violation(item, each) if each else None
                    if problem:
                        raise ConfigError(f"{key}[{i}]={item}: {problem}")
            check_bounds(value, key)
    elif isinstance(node, dict):
        for k, v in node.items():
            check_bounds(v, f"{path}.{k}" if path else str(k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            check_bounds(v, f"{path}[{i}]")
