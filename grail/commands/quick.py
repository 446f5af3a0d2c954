"""``grail --help`` and tab completion without composing the config.

Hydra answers both by composing the whole config and copying its config repository once per
group (seconds on two cores). What they show needs much less: the config groups are the folders
of ``conf/``, their options the YAML files, and the keys of a group the fields of its schema
dataclass, which a part's YAML file names in its defaults (``/schema/<group>/<name>@_here_``), or
the keys its YAML states (a stage's or a task family's, whose schema is its code's). So this
module reads those and nothing else; ``--hydra-help``, ``--cfg`` and the completion of Hydra's own
groups and keys (``hydra/launcher=``, ``hydra.``) still go to Hydra.
"""

from __future__ import annotations

import dataclasses
import os
import re
import shlex

from grail.config import CONF_DIR, SCHEMAS, GrailConfig

HIDDEN = ("schema", "hydra")  # internal groups (conf/hydra/ adds options to Hydra's groups, which Hydra completes)
HYDRA_WORDS = ("hydra/launcher=", "hydra/sweeper=", "hydra.")  # offered beside GRAIL's own
_SCHEMA_LINE = re.compile(r"^\s*-\s*/schema/(?P<group>[\w/]+)/(?P<name>\w+)@_here_", re.MULTILINE)
_DEFAULT_LINE = re.compile(r"^\s*-\s*(?P<group>[\w/]+):\s*(?P<option>\w+)", re.MULTILINE)
_PARENT_LINE = re.compile(r"^\s*-\s*(?P<option>\w+)\s*$", re.MULTILINE)

EXAMPLES = """\
  grail                                          the whole pipeline, offline, on the embedded defaults
  grail experiment=symbols_only                  stop after the grounded symbols
  grail transform=identity                       the paper's failure case: clustering raw odometry
  grail symbols.candidates.policy=sample         label 25 observations per cluster instead of all 1,500
  grail task=goal_facing                         another task family: reach the goal facing a given way
  grail planner=generalized                      an LLM-written generalized planner instead of Fast Downward
  grail llm=openai                               a real provider (OPENAI_API_KEY from the environment)
  grail -m transform.k=1,3,10,30 experiment=symbols_only    a sweep, one job after another"""


def groups() -> dict[str, list[str]]:
    """Config group -> its options (YAML files), the internal ones left out."""
    found: dict[str, list[str]] = {}
    for path in sorted(CONF_DIR.rglob("*.yaml")):
        group = path.parent.relative_to(CONF_DIR).as_posix()
        if group != "." and not group.startswith(HIDDEN):
            found.setdefault(group, []).append(path.stem)
    return found


def default_choices() -> dict[str, str]:
    """Group -> option chosen by ``conf/config.yaml``'s defaults list."""
    text = (CONF_DIR / "config.yaml").read_text()
    return {m["group"]: m["option"] for m in _DEFAULT_LINE.finditer(text.split("\n\n")[0]) if m["option"] != "null"}


def schema_of(group: str, option: str) -> type | None:
    """The schema dataclass an option's YAML file builds on (following ``defaults: [other]``)."""
    path = CONF_DIR / group / f"{option}.yaml"
    for _ in range(5):
        if not path.is_file():
            return None
        text = path.read_text()
        match = _SCHEMA_LINE.search(text)
        if match:
            return SCHEMAS.get(match["group"], {}).get(match["name"])
        parent = _PARENT_LINE.search(text.split("_self_")[0])
        if parent is None:
            return None
        path = path.parent / f"{parent['option']}.yaml"
    return None


def keys_of(schema: type | None, prefix: str) -> list[str]:
    """Completions for the fields of a schema: ``prefix.field=`` or ``prefix.field.`` for a nested one."""
    if schema is None or not dataclasses.is_dataclass(schema):
        return []
    out = []
    for f in dataclasses.fields(schema):
        if f.name.startswith("_"):
            continue
        nested = f.default_factory if f.default_factory is not dataclasses.MISSING else None
        is_nested = nested is not None and dataclasses.is_dataclass(nested)
        out.append(f"{prefix}{f.name}." if is_nested else f"{prefix}{f.name}=")
    return out


def yaml_values(group: str, option: str) -> dict:
    """The values an option's YAML file states, after those of the options it builds on (``defaults: [other]``)."""
    import yaml

    path = CONF_DIR / group / f"{option}.yaml"
    data = yaml.safe_load(path.read_text()) if path.is_file() else None
    if not isinstance(data, dict):
        return {}
    values: dict = {}
    for parent in data.pop("defaults", None) or []:
        if isinstance(parent, str) and parent != "_self_" and not parent.startswith("/"):
            values.update(yaml_values(group, parent))
    return {**values, **data}


def _value_keys(values: dict, prefix: str) -> list[str]:
    return [f"{prefix}{k}." if isinstance(v, dict) else f"{prefix}{k}=" for k, v in values.items()
            if not str(k).startswith("_")]


def candidates(line: str) -> list[str]:
    """What completes the last word of a ``grail ...`` command line."""
    words, current = _words(line)
    before = words[1:] if current == "" else words[1:-1]
    options = groups()
    chosen = {**default_choices(), **{w.split("=", 1)[0]: w.split("=", 1)[1] for w in before
                                      if "=" in w and w.split("=", 1)[0] in options}}
    if "=" in current:
        key, _, value = current.partition("=")
        return [f"{key}={o}" for o in options.get(key.lstrip("+~"), []) if o.startswith(value)]
    if "." in current:
        head, _, tail = current.rpartition(".")
        parts = head.split(".")
        group = parts[0]
        schema: type | None = schema_of(group, chosen[group]) if group in chosen else None
        if schema is None and group in chosen:  # a stage's or a task family's option: the keys it states
            values = yaml_values(group, chosen[group])
            for part in parts[1:]:
                values = values.get(part) if isinstance(values.get(part), dict) else {}
            return [c for c in _value_keys(values, head + ".") if c.startswith(current)]
        if schema is None:
            top = {f.name: f for f in dataclasses.fields(GrailConfig)}
            schema = top[group].default_factory if group in top and callable(top[group].default_factory) else None
        for part in parts[1:]:
            fields = {f.name: f for f in dataclasses.fields(schema)} if schema and dataclasses.is_dataclass(schema) else {}
            schema = fields[part].default_factory if part in fields else None
        return [c for c in keys_of(schema, head + ".") if c.startswith(current)]
    top = [f"{g}=" for g in options] + [f"{g}." for g in options if "/" not in g and g in chosen] + list(HYDRA_WORDS)
    top += [f"{f.name}." if f.name == "paths" else f"{f.name}="
            for f in dataclasses.fields(GrailConfig) if f.name not in options]
    return sorted(c for c in set(top) if c.startswith(current))


def hydra_completes(line: str | None = None) -> bool:
    """Whether the word being completed is Hydra's own (``hydra/launcher=``, ``hydra.``): Hydra answers it
    as stock Hydra does, with the options its plugins bring (it composes the config: a second or two)."""
    _, current = _words(os.environ.get("COMP_LINE", "grail ") if line is None else line)
    return current.lstrip("+~").startswith("hydra")


def _words(line: str) -> tuple[list[str], str]:
    """The words of a command line and the one being completed ("" after a space)."""
    words = shlex.split(line) if line.strip() else []
    return words, "" if line.endswith(" ") or not words else words[-1]


def complete_from_environment() -> str:
    """Answer Hydra's bash completion query (``COMP_LINE`` set by the completion script)."""
    return " ".join(candidates(os.environ.get("COMP_LINE", "grail ")))


def help_text() -> str:
    """``grail --help``: what the command does, its groups and options, examples."""
    width = max(len(g) for g in groups())
    lines = ["grail: a robot names its own actions and writes its own PDDL model (GRAIL).", "",
             "Usage: grail [group=option ...] [key=value ...]      grail -m ... (a sweep)", "",
             "Config groups (default first where one is chosen):"]
    chosen = default_choices()
    for group, opts in groups().items():
        ordered = sorted(opts, key=lambda o: (o != chosen.get(group), o))
        lines.append(f"  {group:<{width}}  {', '.join(ordered)}")
    lines += ["", "Examples:", EXAMPLES, "",
              "Any value can be overridden (key=value, e.g. transform.k=3); `grail --cfg job` prints the whole",
              "config, `grail --hydra-help` Hydra's own options. The README explains every stage and group."]
    return "\n".join(lines)
