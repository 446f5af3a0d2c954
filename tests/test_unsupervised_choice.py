"""The unsupervised choice of the clustering (``symbols.search``, grail/symbols/selection.py).

On the real logs of others (tests/data/real) the choice must be no worse than the defaults against
the motion regimes read off u and wz, which the search never reads; on the simulated default it
must still give the paper's four symbols.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import build_part, compose, run_grail
from test_real_logs import default_run

from grail.symbols.grounding import identifier
from grail.symbols.regimes import regime_ari
from grail.symbols.selection import Candidate, choose, grid

SEARCH = "symbols.search.enabled=true"


def search_settings() -> dict:
    """The YAML's search settings other than the grid and the switch (as a run reads them)."""
    search = compose()["symbols"]["search"]
    return {key: search[key] for key in ("max_symbols", "sample_rows", "resamples", "resample_fraction", "margin")}


def two_cruising_speeds() -> pd.DataFrame:
    """Still, forward at 0.8 and at 1.25 m/s, arcs left and right: five modes, four motions."""
    rng = np.random.default_rng(1)

    def held(n: int, u: float, wz: float) -> np.ndarray:
        return np.column_stack([rng.normal(u, 0.03, n), np.zeros((n, 4)), rng.normal(wz, 0.03, n)])

    values = np.vstack([held(600, 0, 0), held(500, 0.8, 0), held(500, 1.25, 0), held(400, 0.5, 0.6),
                        held(400, 0.5, -0.6)])
    return pd.DataFrame(values, columns=["u", "v", "w", "wx", "wy", "wz"]).assign(t=np.arange(len(values)) * 0.1)


def test_a_motion_split_by_speed_loses_to_the_setting_that_keeps_it_whole() -> None:
    """Without epsilon HDBSCAN splits the two cruising speeds into two clusters of one motion; the
    search prefers the epsilon that merges them, and says why (the rows of the repeated motion)."""
    data = two_cruising_speeds()
    transform = build_part("transform")
    clusterer = build_part("clustering")
    defaults = Candidate(transform.k, clusterer.min_cluster_fraction, 0.0)

    def clusterer_for(c: Candidate):
        return build_part("clustering", f"clustering.min_cluster_fraction={c.min_cluster_fraction}",
                          f"clustering.cluster_selection_epsilon={c.cluster_selection_epsilon}")

    choice = choose(data, grid(defaults, [transform.k], [clusterer.min_cluster_fraction], [0.0, 0.5]),
                    lambda k: transform(data), clusterer_for, min_magnitude=0.05, seed=0, **search_settings())
    assert choice.default.repeated > 0.1 and choice.default.clusters > choice.default.motions
    assert not choice.chosen.candidate.default
    assert choice.chosen.candidate.cluster_selection_epsilon == 0.5
    assert (choice.chosen.clusters, choice.chosen.motions, choice.chosen.repeated) == (4, 4, 0.0)
    table = choice.table()
    assert table["chosen"].sum() == 1 and bool(table.loc[table["default"], "chosen"].iloc[0]) is False


def test_a_bad_grid_value_stops_the_run_before_any_work(tmp_path: Path) -> None:
    result = run_grail("experiment=symbols_only", SEARCH, "symbols.search.min_cluster_fraction=[0.02,1.5]",
                       outputs=tmp_path / "outputs")
    assert result.returncode == 2
    assert result.stderr.strip().splitlines()[-1] == (
        "grail: error: symbols.search.min_cluster_fraction[1]=1.5: must be < 1")
    assert not (tmp_path / "outputs" / "runs").exists()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["husky", "jackal", "lawn mower", "KITTI car"])
def test_the_unsupervised_choice_is_no_worse_than_the_defaults_on_a_real_log(tmp_path: Path, name: str) -> None:
    _, table, clusters, _ = default_run(tmp_path / "defaults", name)
    defaults = regime_ari(table, clusters["cluster"].to_numpy())
    stdout, table, clusters, symbols = default_run(tmp_path / "search", name, SEARCH)
    names = [s["name"] for s in symbols]
    assert 2 <= len(symbols) <= 6, names
    assert len({identifier(n) for n in names}) == len(names), names
    chosen = regime_ari(table, clusters["cluster"].to_numpy())
    assert chosen >= defaults, (names, chosen, defaults)
    assert "unsupervised choice (symbols.search): " in stdout


@pytest.mark.slow
def test_the_simulated_default_with_the_search_still_gives_the_four_paper_symbols(tmp_path: Path) -> None:
    result = run_grail("experiment=symbols_only", SEARCH, "tracking.enabled=false", "figures=false",
                       outputs=tmp_path / "outputs", timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    (run_dir,) = (tmp_path / "outputs").glob("runs/*/*")
    symbols = pd.read_csv(run_dir / "symbols.csv")
    assert sorted(symbols["symbol"]) == ["move forward", "stand still", "turn left", "turn right"]
    ari = float(result.stdout.split("ARI vs commanded actions: ")[1].split()[0])
    assert ari >= 0.95
    searched = pd.read_csv(run_dir / "search.csv")
    assert searched["chosen"].sum() == 1 and len(searched) > 1


@pytest.mark.slow
def test_a_car_cruising_at_8_to_20_m_s_is_still_one_symbol_under_the_search(tmp_path: Path) -> None:
    stdout, _, _, symbols = default_run(tmp_path, "comma2k19 car", SEARCH)
    assert [s["name"] for s in symbols] == ["move forward"]
    assert "unsupervised choice (symbols.search): " in stdout
