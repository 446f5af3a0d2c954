"""Bad configs stop before any work: one line naming the key, exit code 2, nothing left behind.

And one source of truth per value: a part's constructor defaults are its schema's, and the
YAML of each default option states the schema's values.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import os
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import run_grail

from grail import config
from grail.config import resolvers, schemas
from grail.commands.cli import precheck
from grail.errors import ConfigError

BAD = [
    ("transform.k=-1", "transform.k=-1.0: must be > 0"),
    ("clustering.min_cluster_size=1", "clustering.min_cluster_size=1: must be >= 2"),
    ("simulator=nosuch", "simulator=nosuch: no such option; choose one of: "),
    ("transform.kk=3", "transform.kk: unknown key in transform"),
    ("transform.k=abc", "transform.k=abc"),
    ("llm.offline.wrong_rate=1.5", "llm.offline.wrong_rate=1.5: must be <= 1"),
    ("transform.channels=[u,q]", "'q' is not one of: u, v, w, wx, wy, wz"),
    ("symbols/vsma=bag_of_words", "symbols/vsma=bag_of_words: no such option; choose one of: embedding, tfidf"),
    ("llm.offline.domain_mistake=typo", "llm.offline.domain_mistake='typo': choose one of: none, paren"),
    ("llm.offline.wrong_rat=0.1", "llm.offline.wrong_rat: unknown key in llm.offline"),
    ("simulator.rate_hz=0", "simulator.rate_hz=0.0: must be > 0"),
    ("simulator.noise_std=-0.1", "simulator.noise_std=-0.1: must be >= 0"),
    ("simulator.robot=movo", "simulator.robot='movo': choose one of: diffdrive, omni"),
    ("simulator.room_size_m=1", "simulator.room_size_m=1.0: must be > 2"),
    ("simulator.physics_hz=250", "simulator.physics_hz=250: must be a positive whole multiple of rate_hz=20.0"),
    ("seed=-1", "seed=-1: must be >= 0"),
    ("actuation.segments.0.action=jump", "actuation.segments[0].action='jump'"),
]


@pytest.mark.parametrize("override,message", BAD)
def test_bad_value_is_named_in_one_line(override: str, message: str) -> None:
    with pytest.raises(ConfigError) as info:
        precheck([override])
    text = str(info.value)
    assert message in text
    assert "\n" not in text


def test_every_value_of_a_sweep_is_checked() -> None:
    with pytest.raises(ConfigError, match=r"transform.k=-3.0: must be > 0"):
        precheck(["transform.k=1,10,-3", "clustering.min_cluster_size=10,30"])
    precheck(["transform.k=1,10", "clustering.min_cluster_size=10,30"])


def test_default_config_passes() -> None:
    precheck([])
    precheck(["transform=identity"])
    precheck(["transform=standard", "symbols/vsma=embedding"])


@pytest.mark.parametrize("override,message", [BAD[0], BAD[2], BAD[3]])
def test_command_line_exit_code_2_and_nothing_written(outputs: Path, override: str, message: str) -> None:
    result = run_grail(override, outputs=outputs, timeout=120)
    assert result.returncode == 2, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and message in lines[0], result.stderr
    assert list(outputs.iterdir()) == []  # no run folder, no MLflow store, no cache


# --------------------------------------------------------------------------------------------- one source per value


def _schema_default(f: dataclasses.Field) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return dataclasses.MISSING


def _concrete(value: Any) -> bool:
    """A default that states a value (not MISSING, null, an interpolation, an empty container or a nested schema)."""
    if value is dataclasses.MISSING or value is None or value == "???" or dataclasses.is_dataclass(value):
        return False
    if isinstance(value, str) and value.startswith("${"):
        return False
    return not (isinstance(value, (list, dict, tuple)) and len(value) == 0)


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return list(a) == list(b)
    return a == b and type(a) is type(b) or (isinstance(a, (int, float)) and isinstance(b, (int, float))
                                                and not isinstance(a, bool) and not isinstance(b, bool)
                                                and float(a) == float(b))


def _constructor(target: str) -> dict[str, inspect.Parameter]:
    """The parameters of the part's constructor (through a subclass that only passes ``**settings`` on)."""
    module, _, name = target.rpartition(".")
    cls = getattr(importlib.import_module(module), name)
    for klass in inspect.getmro(cls) if inspect.isclass(cls) else [cls]:
        call = klass.__init__ if inspect.isclass(klass) else klass
        params = [p for n, p in inspect.signature(call).parameters.items() if n != "self"]
        if not any(p.kind is p.VAR_KEYWORD for p in params):
            return {p.name: p for p in params}
    return {}


PARTS = [(f"{group}/{name}", schema) for group, options in schemas.SCHEMAS.items() for name, schema in options.items()
         if "_target_" in {f.name for f in dataclasses.fields(schema)} and _concrete(_schema_default(
             next(f for f in dataclasses.fields(schema) if f.name == "_target_")))]


@pytest.mark.parametrize("option,schema", PARTS, ids=[option for option, _ in PARTS])
def test_constructor_defaults_are_the_schemas(option: str, schema: type) -> None:
    fields = {f.name: f for f in dataclasses.fields(schema) if f.name != "_target_"}
    params = _constructor(fields.pop("_target_", None) or schema._target_)
    assert set(fields) <= set(params), f"{option}: schema keys the constructor does not take: {set(fields) - set(params)}"
    for name, param in params.items():
        if param.default is inspect.Parameter.empty or name not in fields:
            continue
        expected = _schema_default(fields[name])
        if _concrete(expected):
            assert _same(param.default, expected), f"{option}: constructor default {name}={param.default!r}, schema {expected!r}"


def _default_options() -> list[tuple[str, str]]:
    """(group, option) of every group conf/config.yaml selects."""
    chosen = yaml.safe_load((config.CONF_DIR / "config.yaml").read_text())["defaults"]
    return [(group, option) for entry in chosen if isinstance(entry, dict)
            for group, option in entry.items() if group in schemas.SCHEMAS and option]


def _yaml_against_schema(values: dict, schema: type, prefix: str) -> list[str]:
    fields = {f.name: f for f in dataclasses.fields(schema)}
    problems = []
    for key, value in values.items():
        if key not in fields:
            continue
        default = _schema_default(fields[key])
        if dataclasses.is_dataclass(default) and isinstance(value, dict):
            problems += _yaml_against_schema(value, type(default), f"{prefix}{key}.")
        elif _concrete(default) and not _same(value, default):
            problems.append(f"{prefix}{key}: YAML {value!r}, schema {default!r}")
    return problems


@pytest.mark.parametrize("group,option", _default_options())
def test_default_options_state_the_schemas_values(group: str, option: str) -> None:
    values = yaml.safe_load((config.CONF_DIR / group / f"{option}.yaml").read_text()) or {}
    schema_ref = next(d for d in values.get("defaults", []) if isinstance(d, str) and d.startswith("/schema/"))
    schema = schemas.SCHEMAS[group][schema_ref.split("@")[0].rsplit("/", 1)[1]]
    assert _yaml_against_schema(values, schema, f"{group}.") == []


def test_robot_choices_are_the_robot_models() -> None:
    from grail.sim.world import ROBOTS

    field = next(f for f in dataclasses.fields(schemas.PyBulletSimulatorConfig) if f.name == "robot")
    assert set(field.metadata["choices"]) == set(ROBOTS)


def test_a_forked_process_names_its_run_folders_with_a_token_of_its_own() -> None:
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: report its token, then leave without running anything of pytest's
        os.write(write, resolvers.grail_path("token").encode())
        os._exit(0)
    os.close(write)
    child_token = os.read(read, 64).decode()
    os.waitpid(pid, 0)
    assert len(child_token) == 6 and child_token != resolvers.grail_path("token")
