"""Where things are: the packaged ``conf/`` and ``prompts/`` folders, and the ``${grail:...}`` resolver.

``${grail:cwd}`` (where the command runs), ``${grail:repo}`` (this checkout), ``${grail:prompts}``
(the packaged prompt templates) and ``${grail:token}`` (a random suffix that makes run folder
names unique) are what the YAML files cannot know by themselves.
"""

from __future__ import annotations

import importlib.resources
import os
import secrets
from pathlib import Path

from omegaconf import OmegaConf

from grail.errors import ConfigError

REPO_ROOT = Path(__file__).resolve().parents[2]  # the checkout (dev tools: faults, bench); site-packages when installed


def package_folder(package: str) -> Path:
    """A data package's folder: ``grail.conf`` and ``grail.prompts`` are the top-level ``conf/`` and
    ``prompts/`` mapped into the package (setup.py), in site-packages for a wheel, in the checkout
    for ``pip install -e .``. Wheels install unpacked, so this is a real folder Hydra can read."""
    return Path(str(importlib.resources.files(package)))


CONF_DIR = package_folder("grail.conf")
PROMPTS_DIR = package_folder("grail.prompts")


def config_groups() -> list[str]:
    """The top-level config groups of ``conf/`` (a key each): those ``config.yaml`` chooses, in its order,
    then the others; not the presets, whose every file sets keys anywhere (``@package _global_``)."""
    chosen = [next(iter(entry)) for entry in OmegaConf.load(CONF_DIR / "config.yaml").get("defaults", [])
              if OmegaConf.is_dict(entry)]
    folders = sorted(p.name for p in CONF_DIR.iterdir() if p.is_dir() and not p.name.startswith(("_", ".", "hydra"))
                     and not all("@package _global_" in f.read_text()[:200] for f in p.glob("*.yaml")))
    return [g for g in chosen if g in folders] + [g for g in folders if g not in chosen]


RUN_TOKEN = secrets.token_hex(3)  # ${grail:token}: one per process, makes run folder names unique


def _new_run_token() -> None:
    """A forked child is another process: it gets a token of its own (two runs never share a folder name)."""
    global RUN_TOKEN
    RUN_TOKEN = secrets.token_hex(3)


os.register_at_fork(after_in_child=_new_run_token)


def grail_path(which: str) -> str:
    """The value of ``${grail:<which>}``. Registered with ``use_cache``: a sweep job in another process
    or on another node (joblib, Ray) gets the values of the process that launched the sweep, as
    Hydra's own ``${now:...}`` does."""
    places = {"cwd": Path.cwd(), "repo": REPO_ROOT, "prompts": PROMPTS_DIR, "token": RUN_TOKEN}
    if which not in places:
        raise ConfigError(f"${{grail:{which}}}: unknown place; choose one of: {', '.join(places)}")
    return str(places[which])


def register_resolvers() -> None:
    """Make ``${grail:...}`` known to OmegaConf (once per process)."""
    if not OmegaConf.has_resolver("grail"):
        OmegaConf.register_new_resolver("grail", grail_path, use_cache=True)
