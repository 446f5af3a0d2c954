"""GRAIL's defaults on logs of real vehicles that others recorded (tests/data/real, each with its SOURCE.md).

Two Clearpath robots (a Husky and a Jackal, robot_localization's test bags), an autonomous lawn
mower (CMU's ranging-radio data set) and two cars (KITTI's odometry ground truth; comma2k19's RAV4).
The default ``experiment=symbols_only`` run must give what a roboticist would call the motions:
at most six symbols, no two of one name, and clusters that agree with the regimes read off u and
wz (grail/symbols/regimes.py) with a regime-ARI of at least 0.6.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
from conftest import REPO, run_grail

from grail.symbols.grounding import identifier
from grail.symbols.regimes import regime_ari, regimes

pytestmark = pytest.mark.slow
REAL = REPO / "tests" / "data" / "real"
LOGS = {  # name -> (the log, its overrides)
    "husky": ("husky_rl_test1/husky_rl_test1.bag", ("simulator.odometry_topic=/husky_velocity_controller/odom",)),
    "jackal": ("jackal_rl_test2/jackal_rl_test2.bag", ("simulator.odometry_topic=/jackal_velocity_controller/odom",)),
    "lawn mower": ("plaza1_mower/plaza1_mower.csv", ()),
    "KITTI car": ("kitti00_car/kitti00_car.csv", ()),
    "comma2k19 car": ("comma2k19_rav4/comma2k19_rav4.csv", ()),
}


def default_run(tmp_path: Path, name: str, *extra: str) -> tuple[str, pd.DataFrame, pd.DataFrame, list[dict]]:
    """The default symbols_only run on one log (with ``extra`` overrides): its summary, table, cluster labels and
    symbols."""
    log, overrides = LOGS[name]
    outputs = tmp_path / "outputs"
    result = run_grail("experiment=symbols_only", "simulator=replay", f"simulator.path={REAL / log}", *overrides,
                       "tracking.enabled=false", "figures=false", *extra, outputs=outputs, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    (run_dir,) = outputs.glob("runs/*/*")
    symbols = json.loads((run_dir / "symbols.json").read_text())["symbols"]
    return (result.stdout, pd.read_parquet(run_dir / "trajectory.parquet"), pd.read_csv(run_dir / "clusters.csv"),
            symbols)


@pytest.mark.parametrize("name", ["husky", "jackal", "lawn mower", "KITTI car"])
def test_the_defaults_give_one_symbol_per_motion_on_a_real_log(tmp_path: Path, name: str) -> None:
    stdout, table, clusters, symbols = default_run(tmp_path, name)
    names = [s["name"] for s in symbols]
    assert 2 <= len(symbols) <= 6, names
    assert len({identifier(n) for n in names}) == len(names), names  # no two symbols of one name
    agreement = regime_ari(table, clusters["cluster"].to_numpy())
    assert agreement >= 0.6, (names, agreement)
    assert f"regime-ARI vs still / straight / arc / spin read off u and wz: {agreement:.3f}" in stdout
    assert "kept at its own" in stdout  # the log's own rate, not resampled to another


def test_a_car_cruising_at_8_to_20_m_s_is_one_symbol(tmp_path: Path) -> None:
    """comma2k19's minute holds one motion (the speed changes, the heading barely): one symbol, moving forward."""
    _, table, _, symbols = default_run(tmp_path, "comma2k19 car")
    assert set(regimes(table)) == {"forward"} and table["u"].min() < 9 and table["u"].max() > 19
    assert [s["name"] for s in symbols] == ["move forward"]


def test_each_real_log_is_small_and_says_where_it_comes_from() -> None:
    for log, _ in LOGS.values():
        path = REAL / log
        assert path.stat().st_size < 2 * 2**20, log
        source = (path.parent / "SOURCE.md").read_text()
        assert "**Origin**" in source and "**Licence**" in source and "**Converted**" in source, log
