"""Prompt templates: the text files under ``prompts/`` that every LLM-facing stage fills in."""

from __future__ import annotations

from pathlib import Path

from grail.errors import ConfigError


def load_template(prompts_dir: str | Path, name: str) -> str:
    """A prompt template file from ``prompts/``; a missing one is a config error naming it."""
    path = Path(prompts_dir) / name
    if not path.is_file():
        choices = sorted(p.name for p in Path(prompts_dir).glob("*.txt"))
        raise ConfigError(f"prompt template {str(path)!r} not found; available: {', '.join(choices)}")
    return path.read_text()
