"""Bad configs stop before any work: one line naming the key, exit code 2, nothing left behind.

And each value is stated once, in YAML: every option states what it needs, no schema repeats it.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import os
import typing
from pathlib import Path

import pytest
from conftest import compose, run_grail
from omegaconf import OmegaConf

from grail import config
from grail.commands.cli import precheck
from grail.commands.quick import default_choices, groups, schema_of, yaml_values
from grail.config import resolvers, schemas, validate
from grail.errors import ConfigError
from grail.pipeline import stage_classes
from grail.stages import stage_names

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
    ("task.n=0", "task.n=0: must be >= 1"),  # a task family's schema (its class's)
    ("task.nn=3", "task.nn: unknown key in task"),
    ("domain.max_repairs=-1", "domain.max_repairs=-1: must be >= 0"),  # a stage's schema
    ("analysis.ablate=some", "analysis.ablate='some': choose one of: rarely, all"),
    ("seed=abc", "seed=abc: Value 'abc' of type 'str' could not be converted to Integer"),
    ("stages=[simulate,symbols,nosuch]", "stages: 'nosuch' is not a stage; choose from: analysis, color_maze"),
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


# --------------------------------------------------------------------------------------------- each value once


def _options() -> list[tuple[str, str]]:
    """(group, option) of every YAML file a user can choose (the presets set keys anywhere: left out)."""
    return [(group, option) for group, options in groups().items() if group != "experiment" for option in options]


@pytest.mark.parametrize("group,option", _options())
def test_every_option_states_every_value_it_needs(group: str, option: str) -> None:
    """A schema gives types and bounds, not values: an option whose YAML leaves one out stops here."""
    cfg = compose(*_choose(group, option))
    validate(cfg)
    stage_classes(cfg)  # the settings of the stages (and of the groups they read), checked by their schemas


def _choose(group: str, option: str) -> list[str]:
    """The overrides that choose an option; a stage's group that the defaults do not choose comes with its stage."""
    if group in default_choices() or "/" in group:
        overrides = [f"{group}={option}"]
    else:
        overrides = [f"+{group}={option}"]
        if group in stage_names():
            stages = ",".join(OmegaConf.load(config.CONF_DIR / "config.yaml").stages)
            overrides.append(f"stages=[{stages},{group}]")
    if (group, option) == ("simulator", "replay"):
        overrides.append("simulator.path=tests/data/example_odometry.csv")
    return overrides


def _stated_twice(values: dict, schema: type, prefix: str) -> list[str]:
    """The keys whose YAML value repeats the schema's own default (a value stated in two places)."""
    fields = {f.name: f for f in dataclasses.fields(schema)}
    twice = []
    for key, value in values.items():
        f = fields.get(key)
        if f is None or key == "_target_":
            continue
        if f.default_factory is not dataclasses.MISSING and dataclasses.is_dataclass(f.default_factory):
            twice += _stated_twice(value or {}, f.default_factory, f"{prefix}{key}.")
        elif f.default is not dataclasses.MISSING and f.default != "???" and f.default == value:
            twice.append(f"{prefix}{key}={value!r}")
    return twice


@pytest.mark.parametrize("group,option", _options())
def test_no_value_is_stated_both_in_yaml_and_in_its_schema(group: str, option: str) -> None:
    """The YAML holds the values; a schema default is only there for what no option states (and its
    ``${...}`` links to the top-level values)."""
    schema = schema_of(group, option)
    if schema is None:  # a stage's or a task family's option: its schema (its code's) has no defaults at all
        return
    assert _stated_twice(yaml_values(group, option), schema, f"{group}.") == []


def _restated(schema: type) -> list[str]:
    """The settings a part's constructor gives a default of its own although its schema supplies them
    (nested parts too, e.g. the LLM's offline responder)."""
    fields = dataclasses.fields(schema)
    target = next((f.default for f in fields if f.name == "_target_"), None)
    restated = []
    if isinstance(target, str) and "." in target:
        module, name = target.rsplit(".", 1)
        parameters = inspect.signature(getattr(importlib.import_module(module), name)).parameters
        restated += [f"{target}({key}={parameters[key].default!r})" for key in (f.name for f in fields)
                     if key in parameters and parameters[key].default is not inspect.Parameter.empty]
    for f in fields:
        nested = typing.get_type_hints(schema).get(f.name)
        for kind in typing.get_args(nested) or (nested,):
            if dataclasses.is_dataclass(kind):
                restated += _restated(kind)
    return restated


# Constructors that still restate their YAML's values; strict: the day one is fixed, its mark must go.
RESTATING: dict[tuple[str, str], str] = {}


@pytest.mark.parametrize("group,option", [
    pytest.param(*choice, marks=pytest.mark.xfail(strict=True, reason=f"{RESTATING[choice]} still has defaults"))
    if choice in RESTATING else choice for choice in _options()])
def test_no_constructor_restates_a_value_its_config_supplies(group: str, option: str) -> None:
    """A part is built with every value its schema lists, so a default in its constructor would be a
    second statement of the YAML's value, free to drift from it (as a world's 240 Hz did from the 60 Hz)."""
    schema = schema_of(group, option)
    if schema is not None:
        assert _restated(schema) == []


def _config_keys(node: object) -> set[str]:
    """Every key of a resolved config, at any depth (the names its values go by)."""
    if not isinstance(node, dict):
        return set()
    return set(node) | {key for value in node.values() for key in _config_keys(value)}


@pytest.mark.parametrize("target", ["grail.sim.maze_world.execute_plan", "grail.sim.maze_world.semantic_check",
                                    "grail.sim.maze_world.DriveSettings", "grail.offline.settings.OfflineSettings"])
def test_what_a_run_hands_values_to_by_hand_states_none_of_them(target: str) -> None:
    """Code the stages call with config values (not a ``_target_`` the config builds) takes each one without a
    default of its own, so none can drift from the YAML (as the plans' 240 Hz did from execution's 60 Hz)."""
    module, name = target.rsplit(".", 1)
    parameters = inspect.signature(getattr(importlib.import_module(module), name)).parameters
    keys = _config_keys(OmegaConf.to_container(compose(), resolve=True))
    assert [f"{key}={p.default!r}" for key, p in parameters.items()
            if key in keys and p.default is not inspect.Parameter.empty] == []


def test_the_schemas_of_stages_and_task_families_hold_no_values() -> None:
    from grail.stages import stage_modules
    from grail.tasks.color_maze import ColorMazeTask
    from grail.tasks.maze import MazeTask

    schemas = [schema for name in stage_modules() for schema in getattr(importlib.import_module(name).STAGE,
                                                                        "schemas", {}).values()]
    schemas += [MazeTask.schema, ColorMazeTask.schema]
    for schema in schemas:
        defaults = {f.name: f.default for f in dataclasses.fields(schema)
                    if f.default is not dataclasses.MISSING and f.default != "???"}
        assert defaults == {}, f"{schema.__name__}: {defaults}"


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
