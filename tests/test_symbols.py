"""Unit tests of the symbol stage's parts on small synthetic data with known answers."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import build_part, compose

import subprocess
import sys

from grail.errors import InputError
from grail.offline.candidate_skill import classify_motion
from grail.symbols.candidates import active_channels, build_prompt, select_rows
from grail.symbols.cluster import NOISE, Clustering, HDBSCANClusterer, check_clusterable, check_values
from grail.symbols.grounding import ground_symbols, identifier
from grail.symbols.merging import merge_same_motions
from grail.symbols.regimes import regime_ari, regimes
from grail.symbols.transform import ArctanTransform, IdentityTransform, StandardTransform
from grail.symbols.vsma import candidate_counts, choose_symbols, normalize, tfidf_vectors
from grail.trajectory import VELOCITY_CHANNELS

TEMPLATE = open("prompts/candidate.txt").read()


def synthetic(n_per: int = 120, seed: int = 0) -> tuple[pd.DataFrame, np.ndarray]:
    """Four motions (forward, left, right, still) with small noise, as a trajectory table."""
    rng = np.random.default_rng(seed)
    motions = [(0.5, 0.0), (0.0, 0.785), (0.0, -0.785), (0.0, 0.0)]
    rows, truth = [], []
    for label, (u, wz) in enumerate(motions):
        for _ in range(n_per):
            row = {c: rng.normal(0, 0.003) for c in VELOCITY_CHANNELS}
            row["u"] += u
            row["wz"] += wz
            rows.append(row)
            truth.append(label)
    table = pd.DataFrame(rows)
    table.insert(0, "t", np.arange(len(table)) / 20.0)
    return table, np.array(truth)


def arctan(*overrides: str) -> ArctanTransform:
    """transform=arctan as a run builds it (conf/transform/arctan.yaml) with these overrides."""
    return build_part("transform", "transform=arctan", *overrides)


def hdbscan_clusterer(*overrides: str) -> HDBSCANClusterer:
    """clustering=hdbscan as a run builds it (conf/clustering/hdbscan.yaml) with these overrides."""
    return build_part("clustering", *overrides)


def test_arctan_deadband_and_scaling() -> None:
    table = pd.DataFrame({"u": [0.01, -0.01, 0.5, -0.5, 0.05]})
    paper = arctan("transform.k=10", "transform.deadband=0.02", "transform.channels=[u]", "transform.scale=none")
    out = paper(table)[:, 0]
    assert out[0] == 0 and out[1] == 0
    assert out[2] == pytest.approx(2 * np.arctan(5)) and out[3] == pytest.approx(-2 * np.arctan(5))
    assert out[4] == pytest.approx(2 * np.arctan(0.5))
    scaled = arctan("transform.k=3", "transform.deadband=0.02", "transform.channels=[u]")  # s: the median moving magnitude, 0.5
    out = scaled(table)[:, 0]
    assert scaled.scales == {"u": 0.5} and out[0] == 0 and out[2] == pytest.approx(2 * np.arctan(3))


def test_the_data_scale_makes_a_car_and_an_indoor_base_alike() -> None:
    """The same motions at 0.15 m/s and at 15 m/s give the same features; drift stays small beside speed."""
    base = pd.DataFrame({"u": [0.0, 0.15, 0.15, 0.0], "v": [0.0, 0.0, 0.0, 0.0], "wz": [0.0, 0.0, 0.6, 0.6]})
    car = base.assign(u=base["u"] * 100, v=[0.0, 0.3, 0.3, 0.0])  # 0.3 m/s of lateral slip at 15 m/s
    transform = arctan("transform.k=3", "transform.deadband=0.05", "transform.channels=[u,v,wz]")
    indoor, road = transform(base), transform(car)
    assert transform.scales["v"] == transform.scales["u"] == 15.0  # v shares the linear channels' scale
    assert np.allclose(indoor[:, [0, 2]], road[:, [0, 2]])
    assert abs(road[1, 1]) < 0.15 * abs(road[1, 0])  # the slip is no motion of its own size


def test_identity_and_standard() -> None:
    table = pd.DataFrame({"u": [1.0, 2.0, 3.0], "v": [0.0, 0.0, 0.0]})
    assert IdentityTransform(["u"])(table)[:, 0].tolist() == [1.0, 2.0, 3.0]
    z = StandardTransform(["u", "v"])(table)
    assert z[:, 0].mean() == pytest.approx(0) and z[:, 0].std() == pytest.approx(1)
    assert z[:, 1].tolist() == [0.0, 0.0, 0.0]  # a constant channel stays finite


def test_hdbscan_finds_the_four_motions_after_arctan() -> None:
    table, truth = synthetic()
    features = arctan("transform.k=10", "transform.deadband=0.02", f"transform.channels=[{','.join(VELOCITY_CHANNELS)}]")(table)
    result = hdbscan_clusterer("clustering.min_cluster_size=30")(features)
    assert result.n_clusters == 4
    assert result.noise_fraction <= 0.05
    assert result.labels[0] == 0  # renumbered by first appearance
    from sklearn.metrics import adjusted_rand_score

    assert adjusted_rand_score(truth, result.labels) > 0.95


def test_hdbscan_sizes_follow_the_log_and_leave_no_worker_process() -> None:
    """min_cluster_size from the fraction of rows; 20,000 rows (HDBSCAN's parallel path) end with no loky worker."""
    clusterer = hdbscan_clusterer("clustering.min_cluster_fraction=0.02", "clustering.max_fit_rows=null")
    assert clusterer.size_for(1500) == 30 and clusterer.size_for(40_000) == 800 and clusterer.size_for(100) == 30
    assert hdbscan_clusterer().size_for(40_000) == 200  # the default fits 10,000 of them: 2 % of the sample
    assert hdbscan_clusterer("clustering.min_cluster_size=12").size_for(40_000) == 12
    script = ("import multiprocessing, numpy as np\n"
              "from grail.config import build\n"
              "from grail.tools.compose import compose\n"
              "x = np.random.default_rng(0).normal(size=(20000, 2))\n"
              "x[:10000] += 8\n"
              "print(build(compose('clustering.max_fit_rows=null').clustering)(x).n_clusters, len(multiprocessing.active_children()))\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["2", "0"]  # two clusters found, and no worker process left to wait for


@pytest.mark.parametrize("value", [1e308, float("inf"), 3e6])
def test_values_hdbscan_cannot_cluster_are_refused_in_one_line(value: float) -> None:
    table, _ = synthetic()
    table.loc[17, "u"] = value
    with pytest.raises(InputError, match=r"^u is (1e\+308|inf|3e\+06) in row 18 \(t=0\.850 s\) of the log: "
                                         r"a value to cluster must be a finite number within ±1e\+06") as info:
        check_clusterable(table, list(VELOCITY_CHANNELS), hdbscan_clusterer())
    assert "\n" not in str(info.value)
    features = np.zeros((4, 2))
    features[2, 1] = float("nan")
    with pytest.raises(InputError, match=r"^wz is nan in row 3 of the features"):
        check_values(features, ["u", "wz"], "the features")


def test_clusters_of_one_motion_become_one_symbol_and_names_stay_distinct() -> None:
    """Forward at two speeds (two clusters, one name and meaning) merge; two 'veer left' of different motions do not."""
    rng = np.random.default_rng(1)
    parts = [(0.9, 0.0, 100), (1.4, 0.0, 80), (1.0, 0.4, 60), (0.02, 1.2, 50)]  # (u, wz, rows) per cluster
    rows = [{"u": u + rng.normal(0, 0.01), "wz": wz + rng.normal(0, 0.01)} for u, wz, n in parts for _ in range(n)]
    table = pd.DataFrame(rows).assign(v=0.0, w=0.0, wx=0.0, wy=0.0)
    labels = np.repeat(np.arange(4), [n for _, _, n in parts])
    names = {0: "move forward", 1: "Move forward", 2: "veer left", 3: "veer left"}
    symbols = ground_symbols(table, labels, names, min_magnitude=0.05)
    merge = merge_same_motions(Clustering(labels, np.ones(len(labels)), 0.5), names, symbols)
    assert merge.clustering.n_clusters == 3 and merge.members[0] == [0, 1] and merge.merged == 1
    assert merge.names == {0: "move forward", 1: "veer left", 2: "veer left 2"}
    assert len({identifier(n) for n in merge.names.values()}) == 3  # no two symbols share a name


def test_regimes_are_read_off_u_and_wz() -> None:
    table = pd.DataFrame({"u": [0.0, 1.0, -0.5, 1.0, 1.0, 0.05, 0.0, 8.0],
                          "wz": [0.01, 0.02, 0.0, 0.3, -0.3, 1.0, -0.8, 0.04]})
    assert list(regimes(table)) == ["still", "forward", "backward", "arc_left", "arc_right", "spin_left", "spin_right",
                                    "forward"]
    assert regime_ari(table, np.arange(8)) < regime_ari(table, np.array([0, 1, 2, 3, 4, 5, 6, 1])) == 1.0


def test_the_offline_responder_judges_drift_and_turning_on_the_spot_relative_to_the_motion() -> None:
    assert classify_motion({"u": 9.0, "v": 0.1, "wz": 0.0}) == "forward"  # 0.1 m/s of drift at 9 m/s
    assert classify_motion({"u": 0.3, "v": 0.1, "wz": 0.0}) == "diagonal"  # a third of the speed: a direction
    assert classify_motion({"u": 17.0, "w": 0.43}) == "forward"  # a road's climb
    assert classify_motion({"u": 0.12, "wz": 1.2}) == "turn_left"  # 0.16 m covered in a quarter turn: on the spot
    assert classify_motion({"u": 0.15, "wz": 0.39}) == "arc_forward_left"  # the simulator's arcs


def test_active_channels_follow_the_data() -> None:
    table, _ = synthetic()
    assert active_channels(table, min_magnitude=0.05, min_fraction=0.01) == ["u", "wz"]
    table["v"] = np.where(np.arange(len(table)) % 10 == 0, 0.3, 0.0)
    assert active_channels(table, min_magnitude=0.05, min_fraction=0.01) == ["u", "v", "wz"]
    assert active_channels(table, 0.05, 0.01, channels=["u", "wz"]) == ["u", "wz"]  # transform.channels chosen


def test_the_prompt_states_the_channels_it_shows() -> None:
    prompt = build_prompt(TEMPLATE, 3, 0.1, {"u": 0.15, "wz": 0.0})
    assert "Only the x body axis linear velocity and z body axis angular velocity are given" in prompt


def test_prompt_is_the_papers_fig_4a() -> None:
    prompt = build_prompt(TEMPLATE, 17, 0.85, {"u": 0.49812, "wz": -0.0012})
    assert prompt.startswith("Row 17, Time 0.85: Given:\n1) x body axis linear velocity: 0.4981,\n")
    assert "2) z body axis angular velocity: -0.0012\n" in prompt
    assert "3) Orient with a standard right-handed body-fixed coordinate system with an up-pointing z-axis." in prompt
    assert prompt.rstrip().endswith("Give only a short (1-3 word) phrase that describes the action of the robot.")


def test_sample_policy_labels_a_sample_per_cluster() -> None:
    labels = np.array([0] * 100 + [1] * 50 + [NOISE] * 5)
    rows = select_rows(labels, "sample", 20, seed=1)
    assert len(rows) == 40 and set(labels[rows]) == {0, 1}
    assert len(select_rows(labels, "all", 20, seed=1)) == len(labels)


def test_vsma_picks_the_majority_phrase_despite_noise() -> None:
    phrases = ["Turn left"] * 30 + ["rotate left"] * 8 + ["spin counterclockwise"] * 4 + ["turn right!"] * 3
    phrases += ["Move forward."] * 40 + ["go straight"] * 5 + ["turn left"] * 2
    frame = pd.DataFrame({"cluster": [0] * 45 + [1] * 47, "candidate": phrases})
    assert choose_symbols(frame, tfidf_vectors) == {0: "turn left", 1: "move forward"}
    counts = candidate_counts(frame)
    top = counts[counts["cluster"] == 0].iloc[0]
    assert (top["candidate"], top["count"]) == ("turn left", 30)


def test_normalize_and_identifier() -> None:
    assert normalize("  Turn   LEFT!! ") == "turn left"
    assert identifier("move forward") == "move_forward"
    assert identifier("90 degree turn") == "a_90_degree_turn"


def test_grounding_meanings_and_primitives_in_physical_units() -> None:
    table, truth = synthetic()
    names = {0: "move forward", 1: "turn left", 2: "turn right", 3: "stand still"}
    symbols = {s.name: s for s in ground_symbols(table, truth, names, min_magnitude=0.05)}
    forward = symbols["move forward"]
    assert forward.meaning.startswith("positive x body axis linear velocity, about 0.50 m/s")
    assert forward.primitive.kind == "translation" and forward.primitive.duration_s == pytest.approx(2.0, rel=0.02)
    left = symbols["turn left"]
    assert left.meaning.startswith("positive z body axis angular velocity, about 0.79 rad/s")
    assert left.primitive.kind == "rotation" and left.primitive.duration_s == pytest.approx(2.0, rel=0.02)
    assert symbols["turn right"].primitive.twist["wz"] < 0
    still = symbols["stand still"]
    assert still.is_null and still.primitive.kind == "null" and still.primitive.twist == {}


def vsma_option(option: str) -> object:
    """The VSMA method ``symbols/vsma=<option>`` builds, composed from conf/ as the command line does."""
    from hydra.utils import instantiate

    return instantiate(compose(f"symbols/vsma={option}").symbols.vsma)


def test_tfidf_is_the_default_vsma_option() -> None:
    assert vsma_option("tfidf").vectorizer(client=None) is tfidf_vectors


def test_embedding_vsma_with_the_packaged_offline_model() -> None:
    pytest.importorskip("sentence_transformers", reason="needs the 'embeddings' extra (make test installs it)")

    vectorize = vsma_option("embedding").vectorizer(client=None)  # no llm.embedding_model: the local model
    vectors = vectorize(["move forward", "advance", "stand still"])
    assert vectors[0] @ vectors[1] > vectors[0] @ vectors[2]  # meaning, with no word in common
    phrases = ["turn left"] * 20 + ["rotate counterclockwise"] * 6 + ["move forward"] * 2
    frame = pd.DataFrame({"cluster": [0] * len(phrases), "candidate": phrases})
    assert choose_symbols(frame, vectorize) == choose_symbols(frame, tfidf_vectors) == {0: "turn left"}
