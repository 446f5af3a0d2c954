"""The PyBullet world stands on the project's own ground (grail/sim/models/plane.urdf), not pybullet_data's."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from test_sim import simulator

from grail.sim import pybullet_sim
from grail.sim.actuation import ActuationSequence
from grail.sim.world import MODELS_DIR
from grail.trajectory import COLUMNS

ROOT = Path(__file__).resolve().parents[1]


def test_the_world_loads_the_projects_ground_slab() -> None:
    with simulator().world() as world:
        p = world.client
        assert p.getBodyInfo(world.plane_id) == (b"ground_link", b"grail_ground")  # names of models/plane.urdf
        (shape,) = p.getCollisionShapeData(world.plane_id, -1)
        assert shape[2] == p.GEOM_BOX and shape[3] == pytest.approx((200.0, 200.0, 10.0))
        assert shape[5][2] == pytest.approx(-5.0)  # its top face is the ground, z = 0
        assert p.getDynamicsInfo(world.plane_id, -1)[0] == 0.0  # static
        assert p.getDynamicsInfo(world.plane_id, -1)[1] == pytest.approx(1.0)  # lateral friction
    assert (MODELS_DIR / "plane.urdf").is_file()


def test_the_world_needs_no_pybullet_data() -> None:
    """A Python where ``import pybullet_data`` fails still builds the world, and the robot rests on the ground."""
    script = (
        "import sys; sys.modules['pybullet_data'] = None\n"  # any import of it raises ImportError
        "from grail.config import build\n"
        "from grail.tools.compose import compose\n"
        "with build(compose().simulator).world() as world:\n"
        "    world.drive({}, duration_s=2.0, rate_hz=20.0)\n"
        "    z = world.client.getBasePositionAndOrientation(world.robot_id)[0][2]\n"
        "    print(round(z, 3), world.model.spawn_z_m)\n"
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert result.returncode == 0, result.stderr[-2000:]
    z, spawn = map(float, result.stdout.split()[-2:])
    assert 0.05 < z <= spawn + 0.01  # standing on the slab, not falling through the floor


def test_the_own_ground_drives_exactly_as_pybullet_datas_plane(monkeypatch: pytest.MonkeyPatch) -> None:
    """The slab has the collision box and friction of pybullet_data's plane.urdf: the odometry is bit-identical."""
    import pybullet_data

    actuation = ActuationSequence([{"action": "forward", "duration_s": 2}, {"action": "left", "duration_s": 2}],
                                  {"forward": {"u": 0.5}, "left": {"wz": 0.8}})
    own = simulator("simulator.noise_std=0.0").run(actuation)
    monkeypatch.setattr(pybullet_sim, "GROUND_URDF", str(Path(pybullet_data.getDataPath()) / "plane.urdf"))
    theirs = simulator("simulator.noise_std=0.0").run(actuation)
    columns = list(COLUMNS)
    assert own["u"].abs().max() > 0.4  # it really drove
    assert np.array_equal(own[columns].to_numpy(float), theirs[columns].to_numpy(float))
