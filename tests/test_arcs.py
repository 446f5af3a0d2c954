"""A robot with no turn in place, from the command line: mazes on a lattice of its own turning radius, or a
refusal in one line that names the cause and the value to change, before anything is written.

The robot is PyBullet's differential drive told never to spin (``actuation=arcs_only``: forward, arcs
left and right, still), a lawn mower and a car recorded by others (tests/data/real/plaza1_mower,
kitti00_car), which only ever turn while driving. Before, both ended after three repairs with "The domain has no action named
veer_left, veer_right": a quarter arc of ~11 s fits no 1 m cell.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from conftest import REPO, run_grail

pytestmark = pytest.mark.slow
QUICK = ("tracking.enabled=false", "figures=false", "symbols.candidates.policy=sample")
LATTICE = re.compile(r"lattice: no turn in place, so cells are the measured turning radius wide \(([\d.]+) m; ")


def lattice_run(outputs: Path, *overrides: str) -> tuple[str, float, Path]:
    """A whole run that must succeed: its summary, the lattice's cell (m) and its run folder."""
    result = run_grail(*overrides, *QUICK, outputs=outputs, timeout=900)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-3000:]
    found = LATTICE.search(result.stdout)
    assert found, result.stdout
    (run_dir,) = outputs.glob("runs/*/*")
    return result.stdout, float(found.group(1)), run_dir


@pytest.mark.parametrize("yaw_rate", [0.15, 0.10])  # radius 0.15 m/s / yaw rate: 1.0 m and 1.5 m
def test_an_arc_only_robot_plans_and_drives_mazes_on_a_lattice_of_its_turning_radius(outputs: Path,
                                                                                   yaw_rate: float) -> None:
    stdout, cell, run_dir = lattice_run(outputs, "actuation=arcs_only", f"actuation.commands.arc_left.wz={yaw_rate}",
                                        f"actuation.commands.arc_right.wz={-yaw_rate}", "task.n=6", "execution.mazes=3",
                                        "execution.correction=false")  # open-loop: the primitives alone
    assert cell == pytest.approx(0.15 / yaw_rate, rel=0.05)  # measured from the clusters, not the commands
    step = re.search(r"a forward step is one cell \('move forward' ([\d.]+) s = one cell \(([\d.]+) m\)\)", stdout)
    assert step and float(step.group(1)) == pytest.approx(cell / 0.15, rel=0.05)  # one cell at 0.15 m/s
    assert float(step.group(2)) == cell  # the step re-grounded to the lattice's cell, not the symbols' 1 m
    on_lattice = json.loads((run_dir / "symbols_lattice.json").read_text())["symbols"]
    assert [s["primitive"]["step"] for s in on_lattice if s["name"] == "move forward"] == [f"one cell ({cell:g} m)"]
    domain = (run_dir / "domain.pddl").read_text()
    arcs = [s for s in json.loads((run_dir / "action_map.json").read_text()).values() if s != "move_forward"]
    assert len(arcs) == 2 and all(f"(:action {a}" in domain for a in arcs) and "left out" not in stdout
    # every maze is solved with the arcs the robot has, as short as its own moves allow, and driven to the goal
    # open-loop, by the primitives alone
    assert "tasks: 6/6 solved by Fast Downward with validated plans" in stdout
    assert "6/6 plans as short as the reference, 0 shorter" in stdout
    plans = [p.read_text() for p in (run_dir / "problems").glob("*.plan")]
    assert len(plans) == 6 and all(any(a in plan for a in arcs) for plan in plans)
    assert re.search(r"semantic agreement (\w+ 100%, ){2}\w+ 100%; robot reached the goal in 3/3 driven mazes", stdout)
    prompt = (run_dir / "domain_attempts" / "prompt.txt").read_text()
    assert f"one step is one cell ({cell:g} m) (translation)" in prompt  # the forward step re-grounded to the cell
    assert prompt.count("one cell ahead and one to the") == 2


def test_the_default_correction_drives_an_arc_only_robot_with_its_own_motions_only(outputs: Path) -> None:
    """Between steps the correction turns a robot in place to square it up; one that has no turn in place is only
    driven forward to the cell centre (the summary says so), and still reaches every goal."""
    stdout, _, _ = lattice_run(outputs, "actuation=arcs_only", "task.n=6", "execution.mazes=3")
    assert "correction between steps: forward to the cell centre only, no turn (the robot has no turn in place)" \
        in stdout
    assert re.search(r"semantic agreement (\w+ 100%, ){2}\w+ 100%; robot reached the goal in 3/3 driven mazes", stdout)


def test_a_real_arc_only_log_gets_a_lattice_of_its_own_turning_radius(outputs: Path) -> None:
    """The lawn mower of CMU's ranging-radio data set turns only while driving, at radii of about 4 m."""
    log = REPO / "tests" / "data" / "real" / "plaza1_mower" / "plaza1_mower.csv"
    stdout, cell, _ = lattice_run(outputs, "simulator=replay", f"simulator.path={log}", "task.n=4", "execution.mazes=2")
    assert 3.0 < cell < 5.0
    assert "tasks: 4/4 solved by Fast Downward with validated plans" in stdout
    assert "robot reached the goal in 2/2 driven mazes" in stdout


def test_a_car_s_lattice_too_wide_for_the_simulated_ground_is_refused_with_the_maze_size_that_fits(outputs: Path) -> None:
    """KITTI's car turns at radii of ~22 m: a 10x10 maze of such cells would be driven off the simulated ground."""
    log = REPO / "tests" / "data" / "real" / "kitti00_car" / "kitti00_car.csv"
    replay = ("simulator=replay", f"simulator.path={log}", "task.n=4", "execution.mazes=2")
    refused = run_grail(*replay, *QUICK, outputs=outputs / "refused", timeout=900)
    assert refused.returncode == 2, refused.stderr[-3000:]
    (line,) = [line for line in refused.stderr.splitlines() if line.startswith("grail: error:")]
    assert "past the simulated ground the execution stage drives on (100 m): set task.rows and task.cols to at " \
           "most 4" in line
    # the maze that fits is driven; not to its goals: the car has no turn in place to square up with between steps,
    # and PyBullet's differential drive, started at the car's 9 m/s off a grid heading (where an arc leaves it),
    # spins on the spot (an acceleration limit stops that, but then its steps fall short of a cell)
    stdout, cell, _ = lattice_run(outputs / "fits", *replay, "task.rows=4", "task.cols=4", "task.min_distance=6",
                                  "gates.goals_reached=false")
    assert 18 < cell < 26 and re.search(r"robot reached the goal in \d/2 driven mazes", stdout)


@pytest.mark.parametrize(("overrides", "cause", "way_out"), [
    (("actuation.commands.arc_left.wz=0.3",),  # radius 0.5 m left, 1 m right
     "no one cell size fits arcs of 0.50 m and 1.00 m", "give the arcs one radius"),
    (("actuation.commands.arc_left.wz=0.3", "actuation.commands.arc_right.wz=-0.3", "domain.lattice=fixed",
      "symbols.grounding.cell_size_m=2"),
     "a quarter arc of 5.2 s fits no 2 m cell", "set domain.lattice=turning_radius (cells 0.50 m wide)"),
    (("actuation.commands.arc_left.wz=0.3", "actuation.commands.arc_right.wz=-0.3"),
     "cells 0.50 m wide are narrower than the simulated robot (simulator.robot=diffdrive) sweeps",
     "give the arcs a wider radius"),
    (("symbols.grounding.turn_angle_deg=45",), "turn_angle_deg=45 makes its turns end off any grid cell",
     "set symbols.grounding.turn_angle_deg=90"),
])
def test_arcs_that_fit_no_grid_are_refused_before_anything_is_written(outputs: Path, overrides: tuple[str, ...],
                                                                      cause: str, way_out: str) -> None:
    result = run_grail("actuation=arcs_only", *overrides, "tracking.enabled=false", outputs=outputs, timeout=300)
    assert result.returncode == 2, result.stderr[-3000:]
    (line,) = [line for line in result.stderr.splitlines() if line.startswith("grail: error:")]
    assert line.startswith("grail: error: the robot has no turn in place: its commands turn only while driving")
    assert cause in line and way_out in line
    assert not (outputs / "runs").exists() and not (outputs / "llm_cache").exists()  # no folder, no LLM asked


def test_the_way_out_of_a_misfit_runs_the_symbols_alone(outputs: Path) -> None:
    """The refusal says: run stages=[simulate,symbols] for the symbols alone; that run builds no task and succeeds."""
    result = run_grail("actuation=arcs_only", "actuation.commands.arc_left.wz=0.3", "stages=[simulate,symbols]",
                       *QUICK, outputs=outputs, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "GRAIL run finished" in result.stdout and "lattice" not in result.stdout
    names = re.findall(r"\s+\[\d+\] '([^']+)'", result.stdout)
    assert len(names) == 4 and len(set(names)) == 4, names  # still, forward and the two arcs
