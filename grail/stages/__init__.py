"""The pipeline's stages, one module each (see :mod:`grail.stages.base`)."""

from __future__ import annotations

import pkgutil

SHARED = ("base",)  # modules of this package that are not a stage


def stage_names() -> list[str]:
    """The stages of this package by module name, without importing them (``stages: [simulate, ...]``)."""
    return sorted(m.name for m in pkgutil.iter_modules(__path__) if m.name not in SHARED)


def stage_modules() -> list[str]:
    """The importable names of this package's stage modules (the server imports them ahead of a command)."""
    return [f"{__name__}.{name}" for name in stage_names()]
