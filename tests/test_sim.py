"""The simulator stage: table shape, determinism, clean body-frame velocities, validation."""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf

from conftest import build_part
from grail.errors import ConfigError
from grail.sim import Simulator
from grail.sim.actuation import ActuationSequence
from grail.sim.pybullet_sim import PyBulletSimulator
from grail.sim.world import ROBOTS
from grail.trajectory import COLUMNS, EVAL_COLUMN

DEFAULT_YAML = Path(__file__).resolve().parents[1] / "conf" / "actuation" / "default.yaml"

# Same content as the recommended conf/actuation/default.yaml, used until that file exists.
_F, _L, _R, _S = "forward", "left", "right", "still"
INLINE_COMMANDS = {_F: {"u": 0.5}, _L: {"wz": math.pi / 4}, _R: {"wz": -math.pi / 4}, _S: {}}
INLINE_SEGMENTS = [
    {"action": a, "duration_s": d}
    for a, d in [
        (_S, 2), (_F, 4), (_L, 2), (_F, 3), (_S, 1), (_R, 3), (_F, 4), (_L, 1), (_S, 2), (_F, 2), (_R, 2),
        (_F, 3), (_S, 2), (_L, 4), (_F, 4), (_R, 2), (_S, 2), (_L, 2), (_F, 3), (_R, 2), (_F, 2), (_S, 2),
        (_L, 2), (_R, 4), (_S, 1), (_F, 3), (_L, 2), (_F, 2), (_S, 1), (_R, 2), (_L, 2), (_S, 2),
    ]
]  # fmt: skip

SETTLE_SAMPLES = 3  # samples after a command change before the base is at the new speed (see report)


def simulator(*overrides: str) -> PyBulletSimulator:
    """The default simulator (conf/simulator/pybullet.yaml) as a run builds it, without a progress bar."""
    return build_part("simulator", "progress=false", *overrides)


def default_actuation() -> ActuationSequence:
    if DEFAULT_YAML.is_file():
        cfg = OmegaConf.load(DEFAULT_YAML)
        return ActuationSequence(cfg.segments, cfg.commands)
    return ActuationSequence(INLINE_SEGMENTS, INLINE_COMMANDS)


@pytest.fixture(scope="module")
def actuation() -> ActuationSequence:
    return default_actuation()


@pytest.fixture(scope="module")
def clean_table(actuation: ActuationSequence) -> pd.DataFrame:
    return simulator("simulator.noise_std=0.0").run(actuation)


@pytest.fixture(scope="module")
def noisy_table(actuation: ActuationSequence) -> pd.DataFrame:
    return simulator("seed=0").run(actuation)


def steady(table: pd.DataFrame) -> pd.DataFrame:
    """Rows at least SETTLE_SAMPLES into their segment (acceleration samples dropped)."""
    segment = (table[EVAL_COLUMN] != table[EVAL_COLUMN].shift()).cumsum()
    return table[table.groupby(segment).cumcount() >= SETTLE_SAMPLES]


# -- the default sequence -------------------------------------------------------------------


def test_physics_at_60_hz_drives_as_240_hz_does(actuation: ActuationSequence, clean_table: pd.DataFrame) -> None:
    """The default 60 Hz (3 physics steps per 20 Hz sample) against 4x the steps: the commanded
    velocities agree within a sixth of the default sensor noise (0.02), the poses within millimetres."""
    fine = simulator("simulator.noise_std=0.0", "simulator.physics_hz=240").run(actuation)
    assert build_part("simulator").physics_hz == 60
    for column in ("u", "wz"):
        assert np.abs(fine[column] - clean_table[column]).max() < 0.02 / 6, column
    for column in ("x", "y"):
        assert np.abs(fine[column] - clean_table[column]).max() < 0.005, column


def test_default_sequence_is_75_s_with_the_paper_mix(actuation: ActuationSequence) -> None:
    assert actuation.total_duration_s == pytest.approx(75.0)
    shares = {a: s / actuation.total_duration_s for a, s in actuation.time_per_action().items()}
    assert shares == pytest.approx({"forward": 0.4, "left": 0.2, "right": 0.2, "still": 0.2}, abs=0.06)
    assert all(1.0 <= s["duration_s"] <= 4.0 for s in actuation.segments)


# -- the table ------------------------------------------------------------------------------


def test_table_has_1500_rows_and_the_13_columns_plus_eval(noisy_table: pd.DataFrame) -> None:
    assert list(noisy_table.columns) == [*COLUMNS, EVAL_COLUMN]
    assert len(noisy_table) == 1500
    np.testing.assert_array_equal(noisy_table["t"].to_numpy(), np.arange(1500) / 20.0)
    assert set(noisy_table[EVAL_COLUMN]) == {"forward", "left", "right", "still"}
    assert not noisy_table[list(COLUMNS)].isna().any().any()


def test_same_seed_gives_identical_table(actuation: ActuationSequence, noisy_table: pd.DataFrame) -> None:
    again = simulator("seed=0").run(actuation)
    pd.testing.assert_frame_equal(noisy_table, again, check_exact=True)


def test_different_seed_changes_only_the_noise(
    actuation: ActuationSequence, noisy_table: pd.DataFrame, clean_table: pd.DataFrame
) -> None:
    other = simulator("seed=1").run(actuation)
    values = list(COLUMNS[1:])
    assert not np.array_equal(noisy_table[values].to_numpy(), other[values].to_numpy())
    np.testing.assert_array_equal(noisy_table["t"].to_numpy(), other["t"].to_numpy())
    noise = (noisy_table[values] - clean_table[values]).to_numpy()
    assert noise.std() == pytest.approx(0.02, rel=0.05)  # the configured sensor noise (conf/simulator/pybullet.yaml)
    assert abs(noise.mean()) < 0.0005


def test_body_frame_velocities_match_the_commands(actuation: ActuationSequence, clean_table: pd.DataFrame) -> None:
    stats = steady(clean_table).groupby(EVAL_COLUMN)[["u", "v", "wz"]].agg(["mean", "std"])
    for action, twist in actuation.commands.items():
        for channel in ("u", "v", "wz"):
            assert stats.loc[action, (channel, "mean")] == pytest.approx(twist[channel], abs=0.01), (action, channel)
            assert stats.loc[action, (channel, "std")] < 0.01, (action, channel)


def test_only_planar_channels_move(clean_table: pd.DataFrame) -> None:
    """As in the paper: apart from x, y, u, wz and yaw the values stay (near) zero."""
    quiet = steady(clean_table)
    for channel in ("v", "w", "wx", "wy", "pitch", "roll"):
        assert quiet[channel].abs().mean() < 0.005, channel
    assert clean_table["z"].to_numpy() == pytest.approx(ROBOTS["diffdrive"].spawn_z_m, abs=0.002)


def test_acceleration_takes_only_a_few_samples(actuation: ActuationSequence, clean_table: pd.DataFrame) -> None:
    command = pd.DataFrame([actuation.commands[a] for a in clean_table[EVAL_COLUMN]])
    off = ((clean_table["u"] - command["u"]).abs() > 0.05) | ((clean_table["wz"] - command["wz"]).abs() > 0.05)
    segment = (clean_table[EVAL_COLUMN] != clean_table[EVAL_COLUMN].shift()).cumsum()
    assert off.groupby(segment).sum().max() <= SETTLE_SAMPLES
    assert off.mean() < 0.06


def test_robot_stays_well_inside_the_room(
    actuation: ActuationSequence, clean_table: pd.DataFrame, caplog: pytest.LogCaptureFixture
) -> None:
    half_room = 30.0 / 2
    reach = np.hypot(clean_table["x"], clean_table["y"]).max() + 0.35  # + the robot's half diagonal
    assert reach < half_room - 2.0
    with caplog.at_level(logging.WARNING, logger="grail.sim.pybullet_sim"):
        simulator("simulator.noise_std=0.0").run(actuation)
    assert "room wall" not in caplog.text


def test_pybullet_simulator_is_a_simulator() -> None:
    built = simulator()
    assert isinstance(built, PyBulletSimulator) and isinstance(built, Simulator)


# -- validation -----------------------------------------------------------------------------


def test_physics_rate_must_be_a_multiple_of_the_sample_rate() -> None:
    # A relation between two values, checked by the simulator; each value's own bounds are the
    # schema's (tests/test_config.py).
    with pytest.raises(ConfigError) as info:
        simulator("simulator.physics_hz=250", "simulator.rate_hz=20.0")
    message = str(info.value)
    assert "physics_hz=250" in message and "whole multiple of rate_hz=20.0" in message and "\n" not in message


def test_lateral_command_on_diffdrive_raises_config_error() -> None:
    sideways = ActuationSequence([{"action": "strafe", "duration_s": 1}], {"strafe": {"v": 0.2}})
    with pytest.raises(ConfigError, match="diffdrive") as info:
        simulator().run(sideways)
    assert "strafe" in str(info.value)


@pytest.mark.parametrize(
    ("segments", "shown"),
    [
        ([{"action": "jump", "duration_s": 1}], "actuation.segments[0].action='jump': not in commands (forward, still)"),
        ([{"action": "forward", "duration_s": 0}], "actuation.segments[0].duration_s=0"),
        ([{"action": "still", "duration_s": 1}, {"action": "forward", "duration_s": -2}], "segments[1].duration_s=-2"),
        ([], "actuation.segments=[]"),
        ([{"action": "forward"}], "actuation.segments[0]"),
    ],
)
def test_bad_segments_raise_config_error(segments: list, shown: str) -> None:
    with pytest.raises(ConfigError) as info:
        ActuationSequence(segments, {"forward": {"u": 0.5}, "still": {}})
    assert shown in str(info.value)


def test_bad_twist_key_raises_config_error() -> None:
    with pytest.raises(ConfigError, match="vx"):
        ActuationSequence([{"action": "go", "duration_s": 1}], {"go": {"vx": 0.5}})


def test_actuation_accepts_omegaconf_and_answers_command_at() -> None:
    cfg = OmegaConf.create(
        {"segments": [{"action": "still", "duration_s": 2}, {"action": "go", "duration_s": 1.5}], "commands": {"go": {"u": 0.5}, "still": {}}}
    )
    seq = ActuationSequence(cfg.segments, cfg.commands)
    assert seq.total_duration_s == pytest.approx(3.5)
    assert seq.command_at(0.0) == ("still", {"u": 0.0, "v": 0.0, "wz": 0.0})
    assert seq.command_at(1.95)[0] == "still"
    assert seq.command_at(2.0) == ("go", {"u": 0.5, "v": 0.0, "wz": 0.0})  # a boundary starts the next segment
    assert seq.command_at(3.45)[0] == "go"
    with pytest.raises(ValueError):
        seq.command_at(4.0)


# -- the world ------------------------------------------------------------------------------


def test_urdf_geometry_matches_the_robot_model() -> None:
    model = ROBOTS["diffdrive"]
    with simulator().world() as world:
        p = world.client
        joints = {p.getJointInfo(world.robot_id, j)[1].decode(): j for j in range(p.getNumJoints(world.robot_id))}
        left = p.getJointInfo(world.robot_id, joints[model.left_wheel_joint])[14]
        right = p.getJointInfo(world.robot_id, joints[model.right_wheel_joint])[14]
        assert left[1] - right[1] == pytest.approx(model.track_width_m)
        shape = p.getCollisionShapeData(world.robot_id, joints[model.left_wheel_joint])[0]
        assert shape[3][0] == pytest.approx(model.wheel_radius_m)  # sphere radius


def test_drive_reports_body_frame_velocity_whatever_the_heading() -> None:
    with simulator().world() as world:
        world.reset_pose(1.0, 2.0, math.pi / 2)
        samples = world.drive({"u": 0.5}, duration_s=2.0, rate_hz=20.0)
        assert len(samples) == 40
        last = samples[-1]
        assert last["u"] == pytest.approx(0.5, abs=0.01)
        assert last["v"] == pytest.approx(0.0, abs=0.01)
        x, y, yaw = world.pose()
        assert x == pytest.approx(1.0, abs=0.02) and y > 2.8  # moved along world +y
        assert yaw == pytest.approx(math.pi / 2, abs=0.02)


def test_several_worlds_live_side_by_side() -> None:
    with simulator().world() as a, simulator().world() as b:
        a.drive({"u": 0.5}, duration_s=1.0, rate_hz=20.0)
        b.drive({"wz": math.pi / 4}, duration_s=1.0, rate_hz=20.0)
        assert a.pose()[0] > 0.3 and abs(a.pose()[2]) < 0.02
        assert abs(b.pose()[0]) < 0.02 and b.pose()[2] > 0.6


def test_collisions_with_boxes_and_room_walls_are_reported() -> None:
    with simulator("simulator.room_size_m=4.0").world() as world:
        box = world.add_box((1.0, 0.0), (0.1, 1.0, 0.5))
        world.drive({"u": 0.5}, duration_s=0.5, rate_hz=20.0)
        assert not world.in_collision_with([box])
        world.drive({"u": 0.5}, duration_s=2.0, rate_hz=20.0)
        assert world.in_collision_with([box])
        assert not world.touches_room_walls()
        world.reset_pose(0.0, 0.0, math.pi)
        world.drive({"u": 0.5}, duration_s=5.0, rate_hz=20.0)
        assert world.touches_room_walls()
