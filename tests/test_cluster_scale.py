"""A log longer than ``clustering.max_fit_rows`` is clustered on a sample, and every row still gets a label.

HDBSCAN is fitted on a seeded sample of that many rows and the other rows are assigned with its
``approximate_predict``; the LLM labels the fitted rows only, so neither the fit nor the prompts
grow with the log. The hour at 50 Hz this is for is measured by ``make bench SECTIONS=scale``;
here a small ``max_fit_rows`` makes real logs of a few thousand rows "long".
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import REPO, build_part, run_grail
from sklearn.metrics import adjusted_rand_score

from grail.symbols.cluster import NOISE
from grail.symbols.grounding import identifier
from grail.symbols.regimes import regime_ari
from grail.trajectory import method_view

REAL = REPO / "tests" / "data" / "real"
KITTI = REAL / "kitti00_car" / "kitti00_car.csv"  # 4,525 rows of a car's ground-truth poses at ~10 Hz
LOGS = (("husky_rl_test1/husky_rl_test1.bag", "/husky_velocity_controller/odom"),
        ("jackal_rl_test2/jackal_rl_test2.bag", "/jackal_velocity_controller/odom"),
        ("plaza1_mower/plaza1_mower.csv", None), ("kitti00_car/kitti00_car.csv", None),
        ("comma2k19_rav4/comma2k19_rav4.csv", None))


def _table(log: Path, topic: str | None = None) -> pd.DataFrame:
    topics = (f"simulator.odometry_topic={topic}",) if topic else ()
    return method_view(build_part("simulator", "simulator=replay", f"simulator.path={log}", "progress=false",
                                  *topics).run())


def test_a_sample_finds_the_clusters_of_every_row_and_labels_every_row() -> None:
    features = build_part("transform")(_table(KITTI))
    whole = build_part("clustering")(features)
    sampled = build_part("clustering", "clustering.max_fit_rows=1000", "progress=false")(features)
    assert whole.fitted is None  # the default fits this log whole
    assert len(sampled.fitted) == 1000 and len(set(sampled.fitted.tolist())) == 1000
    assert len(sampled.labels) == len(features)
    assert set(sampled.labels.tolist()) <= set(sampled.cluster_ids()) | {NOISE}
    rest = np.setdiff1d(np.arange(len(features)), sampled.fitted)
    assert np.mean(sampled.labels[rest] != NOISE) > 0.9  # the assigned rows joined clusters, not noise
    assert sampled.n_clusters == whole.n_clusters
    assert adjusted_rand_score(whole.labels, sampled.labels) > 0.9  # the same action types as the whole fit
    again = build_part("clustering", "clustering.max_fit_rows=1000", "progress=false")(features)
    assert np.array_equal(again.labels, sampled.labels)  # the sample is seeded: a rerun gives the same labels
    other = build_part("clustering", "clustering.max_fit_rows=1000", "progress=false", "seed=1")(features)
    assert not np.array_equal(other.fitted, sampled.fitted)


def test_every_real_test_log_is_clustered_whole_with_the_defaults() -> None:
    """The sample only starts above every log kept here, so their results are those of a fit on every row."""
    clusterer = build_part("clustering")
    for log, topic in LOGS:
        rows = len(_table(REAL / log, topic))
        assert clusterer.fit_rows(rows) is None, (log, rows, clusterer.max_fit_rows)


@pytest.mark.slow
def test_a_run_on_a_sample_labels_every_row_and_asks_only_for_the_sample(tmp_path: Path) -> None:
    outputs = tmp_path / "outputs"
    result = run_grail("experiment=symbols_only", "simulator=replay", f"simulator.path={KITTI}",
                       "clustering.max_fit_rows=1000", "tracking.enabled=false", "figures=false", outputs=outputs)
    assert result.returncode == 0, result.stderr[-3000:]
    (run_dir,) = outputs.glob("runs/*/*")
    table = pd.read_parquet(run_dir / "trajectory.parquet")
    clusters = pd.read_csv(run_dir / "clusters.csv")
    assert len(clusters) == len(table) > 1000 and clusters["cluster"].notna().all()
    assert f"HDBSCAN fitted on a sample of 1,000 of {len(table):,} rows" in result.stdout  # the summary says so
    candidates = pd.read_csv(run_dir / "candidates.csv")
    assert len(candidates) == 1000  # policy "all" labels the fitted rows, not every row of the log
    assert "LLM: 40 calls" in result.stdout  # 25 rows a request
    names = [s["name"] for s in json.loads((run_dir / "symbols.json").read_text())["symbols"]]
    assert 2 <= len(names) <= 6 and len({identifier(n) for n in names}) == len(names), names
    assert regime_ari(table, clusters["cluster"].to_numpy()) >= 0.6
