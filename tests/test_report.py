"""report.html: self-contained, and its figures really render in a browser (headless Chromium)."""

from __future__ import annotations

import html as html_lib
import json
import re
import shutil
import subprocess
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from conftest import build_part, run_grail  # noqa: E402

from grail.run_report import REPORT_NAME, figure_label, write_report  # noqa: E402

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]
# Appended to a copy of the page: at the load event (which waits for every image to load or fail)
# it writes each <img>'s decoded pixel width, 0 for an image the browser could not decode.
PROBE = """<script>
window.addEventListener('load', () => {
  const widths = Array.from(document.images).map(i => (i.complete && i.naturalWidth > 0) ? i.naturalWidth : 0);
  const p = document.createElement('pre'); p.id = 'probe'; p.textContent = JSON.stringify(widths);
  document.body.appendChild(p);
});
</script>"""


def rendered_widths(html: Path, workdir: Path) -> list[int]:
    """Open the page in headless Chromium; the natural width of each image (0 = did not decode)."""
    chromium = shutil.which("chromium")
    if chromium is None:
        pytest.fail("chromium is not installed: `make test` installs it (apt-get install chromium)")
    probe = workdir / "probe.html"
    probe.write_text(html.read_text().replace("</body>", PROBE + "</body>"))
    profile = workdir / "chromium-profile"
    result = subprocess.run([chromium, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", "--virtual-time-budget=15000",
                             "--dump-dom", probe.as_uri()], capture_output=True, text=True, timeout=180)
    found = re.search(r'<pre id="probe">(.*?)</pre>', result.stdout)
    assert found, f"the probe did not run: {result.stderr[-1500:]}"
    return json.loads(found.group(1))


def _figure(path: Path, width_in: float) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(width_in, 2))
    ax.plot([0, 1, 2], [0, 1, 0])
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


@pytest.fixture
def run_dir(tmp_path: Path) -> Path:
    """A run folder as the stages leave it: figures (one in a stage subfolder) and CSV tables."""
    folder = tmp_path / "run"
    _figure(folder / "fig3a_trajectory.png", 6)
    _figure(folder / "analysis" / "fig10b_ranking.png", 4)
    _figure(folder / "fig6d_mazes.png", 5)
    pd.DataFrame({"rule": ["move_forward", "turn_left"], "total": [452, 68], "mean": [18.08, 2.72]}).to_csv(
        folder / "rule_usage.csv", index=False)
    pd.DataFrame({"row": range(500), "candidate": ["move forward"] * 500}).to_csv(folder / "candidates.csv", index=False)
    return folder


METRICS = {"llm_calls": 1501.0, "llm_cache_hits": 0.0, "llm_prompt_tokens": 70000.0, "llm_completion_tokens": 2402.0,
           "llm_cost_usd": 0.0123, "time_simulate_s": 3.25, "time_symbols_s": 14.5, "ari": 0.956}


def test_report_is_self_contained_with_figures_tables_llm_and_link(run_dir: Path) -> None:
    path = write_report(run_dir, "transform:\n  _target_: grail.symbols.transform.ArctanTransform\n  k: 10.0\nseed: 0\n",
                        METRICS, "http://127.0.0.1:5000/#/experiments/1/runs/abc", "GRAIL run finished\n  clusters: 4")
    assert path == run_dir / REPORT_NAME
    html = path.read_text()
    sources = re.findall(r'<img src="([^"]*)"', html)
    assert len(sources) == 3 and all(s.startswith("data:image/png;base64,") for s in sources)
    assert not re.search(r'(src|href)="(?!data:|http://127.0.0.1:5000/#/experiments/1/runs/abc)', html)
    order = [html.index(label) for label in ("Fig. 3A", "Fig. 6D", "Fig. 10B")]
    assert order == sorted(order)  # the paper's figure order, wherever the stage wrote them
    assert "Odometry recorded while the robot ran the initial actuation sequence." in html
    assert "Rule usage (Fig. 9)" in html and "<td>move_forward</td>" in html and "18.08" in html
    assert "candidates.csv (500 rows)" in html  # too long to show: named, not dumped
    assert "ArctanTransform" in html and "k=10.0" in html
    assert re.search(r"requests sent</td><td class=\"num\">1501<", html)
    assert re.search(r"cost \(USD\)</td><td class=\"num\">0.0123<", html)
    assert re.search(r"simulate</td><td class=\"num\">3.25<", html)
    assert '<a href="http://127.0.0.1:5000/#/experiments/1/runs/abc">' in html


@pytest.mark.chromium
def test_figures_render_in_headless_chromium(run_dir: Path, tmp_path: Path) -> None:
    path = write_report(run_dir, "seed: 0\n", METRICS, "sqlite:///x/mlflow.db run abc", "")
    assert rendered_widths(path, tmp_path) == [600, 500, 400]  # fig3a, fig6d, analysis/fig10b, in pixels


@pytest.mark.chromium
def test_the_browser_check_catches_a_broken_figure(run_dir: Path, tmp_path: Path) -> None:
    path = write_report(run_dir, "seed: 0\n", METRICS, "", "")
    html = path.read_text()
    first = html.index("data:image/png;base64,") + len("data:image/png;base64,")
    path.write_text(html[:first] + "iVBORw0KGgoAAAANSUhEUgAA" + html[first + 200:])  # a corrupt PNG
    assert rendered_widths(path, tmp_path)[0] == 0


def test_figure_labels_follow_the_paper() -> None:
    assert figure_label("fig3bd_clustering") == ("Fig. 3B–D", "HDBSCAN on the raw odometry (B) and on the "
                                                 "scaled-arctangent transformed data (C, D).")
    assert figure_label("fig12x_new_panel") == ("Fig. 12X", "New panel")
    label, caption = figure_label("fig10c_before_after")
    assert label == "Fig. 10C" and caption.startswith("Before and after pruning (GRAIL's addition to Fig. 10)")
    assert figure_label("some_plot") == ("some plot", "")


@pytest.mark.slow
@pytest.mark.chromium
def test_report_of_a_real_run_renders_its_figures(warm_outputs: Path, tmp_path: Path) -> None:
    outputs = warm_outputs  # the answers from the warm store; the report is about the run's files, not MLflow
    result = run_grail("experiment=symbols_only", "symbols.candidates.policy=sample", "tracking.enabled=false",
                       outputs=outputs)
    assert result.returncode == 0, result.stderr[-3000:]
    (run,) = (p for p in (outputs / "runs").glob("*/*") if p.is_dir())
    path = write_report(run, (run / "config.yaml").read_text(), {"llm_calls": 20.0}, "sqlite:///x run y", result.stdout)
    widths = rendered_widths(path, tmp_path)
    assert len(widths) == len(list(run.rglob("*.png"))) >= 3 and all(w > 0 for w in widths)
    assert "Fig. 3B–D" in path.read_text() and "HDBSCANClusterer" in path.read_text()


def screenshot(html: Path, png: Path, workdir: Path, width: int = 1280) -> Path:
    """A full-height screenshot of the page in headless Chromium (kept with the test's files)."""
    chromium = shutil.which("chromium")
    if chromium is None:
        pytest.fail("chromium is not installed: `make test` installs it (apt-get install chromium)")
    subprocess.run([chromium, *CHROMIUM_FLAGS, f"--user-data-dir={workdir / 'chromium-shot'}", "--hide-scrollbars",
                    f"--window-size={width},4000", "--virtual-time-budget=15000", f"--screenshot={png}", html.as_uri()],
                   capture_output=True, text=True, timeout=180)
    return png


OVERFLOW_PROBE = """<script>
window.addEventListener('load', () => {
  const p = document.createElement('pre'); p.id = 'overflow';
  p.textContent = JSON.stringify([document.documentElement.scrollWidth, window.innerWidth]);
  document.body.appendChild(p);
});
</script>"""


def test_clusters_keep_their_colour_and_name_in_every_panel() -> None:
    import numpy as np
    from matplotlib.figure import Figure

    from grail.report.figures import _scatter, matched_palette

    raw = np.array([0] * 50 + [1] * 30 + [-1] * 2)  # raw cluster 0 is the final cluster 2, raw 1 the final 0
    final = np.array([2] * 50 + [0] * 30 + [-1] * 2)
    assert matched_palette(raw, final) == {0: 2, 1: 0}
    ax = Figure().subplots()
    _scatter(ax, np.zeros((82, 2)), final, "D", ["u [m/s]", "wz [rad/s]"], None, {0: "move forward", 2: "stand still"})
    assert "2 clusters, 2.4% noise" in ax.get_title()  # one decimal, as the run summary prints it
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["0: move forward", "2: stand still", "noise"]
    assert ax.get_xlabel() == "u [m/s]"


@pytest.mark.slow
@pytest.mark.chromium
def test_report_of_a_default_run_reads_well_in_chromium(warm_outputs: Path, tmp_path: Path) -> None:
    outputs = warm_outputs  # the answers from the warm store; the report is about the run's files, not MLflow
    result = run_grail("execution.mazes=1", "symbols.candidates.policy=sample", "tracking.enabled=false",
                       outputs=outputs)
    assert result.returncode == 0, result.stderr[-3000:]
    (run,) = (p for p in (outputs / "runs").glob("*/*") if p.is_dir())
    assert "report.html" in result.stdout
    html = (run / REPORT_NAME).read_text()
    assert html.count("Rule usage (Fig. 9)") == 1 and "analysis/rule_usage.csv" not in html  # listed once
    assert "Frequency classes: a rule is often used when it makes up at least 33.3% of all plan steps" in html
    frequency = pd.read_csv(run / "analysis" / "frequency.csv", index_col="rule")
    assert frequency.loc["move_forward", "class"] == "often" and frequency.loc["move_forward", "share"] > 0.7
    accepted, pruned = html.index("Accepted domain (Fig. 6A)"), html.index("Pruned domain")
    assert accepted < pruned and "Nothing pruned" in html  # the default objective keeps every rule
    assert html.count("(define (domain") == 1  # the accepted domain only, no copy of it as the pruned one
    assert "Before and after pruning" in html

    probe = tmp_path / "overflow.html"
    probe.write_text(html.replace("</body>", OVERFLOW_PROBE + "</body>"))
    chromium = shutil.which("chromium")
    dom = subprocess.run([chromium, *CHROMIUM_FLAGS, f"--user-data-dir={tmp_path / 'profile'}", "--window-size=1280,900",
                          "--virtual-time-budget=15000", "--dump-dom", probe.as_uri()],
                         capture_output=True, text=True, timeout=180).stdout
    page_width, window_width = json.loads(re.search(r'<pre id="overflow">(.*?)</pre>', dom).group(1))
    assert page_width <= window_width  # wide tables scroll inside their box, not the page
    shot = screenshot(run / REPORT_NAME, tmp_path / "report.png", tmp_path)
    print(f"report screenshot: {shot}")
    assert shot.is_file() and shot.stat().st_size > 50_000


def _drawn(monkeypatch: pytest.MonkeyPatch) -> list:
    """The figures the drawing functions make, as objects (each saved as usual too)."""
    from grail.report import figures

    made = []
    real = figures.save_figure
    monkeypatch.setattr(figures, "save_figure", lambda fig, path, rect=None: made.append(fig) or real(fig, path, rect))
    return made


def test_fig3c_draws_the_transform_as_applied_and_3d_shows_the_stand_still_samples(tmp_path: Path,
                                                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    """Fig. 3C drew 2·atan(10x) without the deadband the run applies; in 3D the 281 stand-still samples,
    all at f = (0, 0), were one dot hidden under the rest."""
    import numpy as np

    from grail.report.figures import clustering_figure

    rng = np.random.default_rng(0)
    still = rng.normal(0, 0.01, size=(281, 2))  # sensor noise while standing: inside the 0.05 deadband
    moving = np.vstack([rng.normal([0.15, 0.0], 0.01, size=(300, 2)), rng.normal([0.0, 0.5], 0.02, size=(300, 2))])
    raw = np.vstack([still, moving])
    table = pd.DataFrame({"u": raw[:, 0], "wz": raw[:, 1]})
    transform = build_part("transform", "transform=arctan", "transform.k=10.0", "transform.deadband=0.05",
                           "transform.channels=[u,wz]", "transform.scale=none")
    features = transform(table)
    labels = np.array([0] * 281 + [1] * 300 + [2] * 300)
    made = _drawn(monkeypatch)
    clustering_figure(raw, labels, features, labels, ["u", "wz"], 10.0, tmp_path / "fig3bd.png")
    (fig,) = made
    panel_c, panel_d = fig.axes[1], fig.axes[2]
    x, f = panel_c.lines[0].get_data()  # the curve the u samples lie on
    assert np.all(f[np.abs(x) < 0.04] == 0) and np.allclose(f[np.abs(x) > 0.06], 2 * np.arctan(10 * x[np.abs(x) > 0.06]))
    samples = panel_c.collections[0].get_offsets()
    assert np.allclose(np.sort(samples[:, 1]), np.sort(features[:, 0]))  # and they are the run's own values
    assert any("deadband" in text.get_text() for text in panel_c.get_legend().get_texts())
    assert [t.get_text() for t in panel_d.texts] == ["281 samples here"]  # where they all lie, on top


def test_fig5a_panels_share_one_count_scale(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from grail.report.figures import candidates_figure

    counts = pd.DataFrame({"cluster": [0, 0, 1, 1], "candidate": ["forward", "ahead", "turn left", "rotate"],
                           "count": [1400, 100, 60, 12]})
    made = _drawn(monkeypatch)
    candidates_figure(counts, {0: "forward", 1: "turn left"}, tmp_path / "fig5a.png")
    (fig,) = made
    assert fig.axes[0].get_xlim() == fig.axes[1].get_xlim()  # 60 answers look small beside 1,400


# --- what a reviewer of the paper reads off the report: Figs. 6C, 10B, 10C and the config table ------------------

SEEN_PROBE = """<script>
window.addEventListener('load', () => {
  const seen = {
    captions: Array.from(document.querySelectorAll('figcaption')).map(e => e.innerText),
    decoded: Array.from(document.images).map(i => (i.complete && i.naturalWidth > 0) ? i.naturalWidth : 0),
    config: Array.from(document.querySelector('table').rows).slice(1).map(r => Array.from(r.cells).map(c => c.innerText)),
  };
  const p = document.createElement('pre'); p.id = 'seen'; p.textContent = JSON.stringify(seen);
  document.body.appendChild(p);
});
</script>"""


def seen_in_chromium(html: Path, workdir: Path) -> dict:
    """The figure captions, each image's decoded width and the config table's rows, as Chromium lays the page out."""
    chromium = shutil.which("chromium")
    if chromium is None:
        pytest.fail("chromium is not installed: `make test` installs it (apt-get install chromium)")
    probe = workdir / "seen.html"
    probe.write_text(html.read_text().replace("</body>", SEEN_PROBE + "</body>"))
    result = subprocess.run([chromium, *CHROMIUM_FLAGS, f"--user-data-dir={workdir / 'chromium-seen'}",
                             "--virtual-time-budget=15000", "--dump-dom", probe.as_uri()],
                            capture_output=True, text=True, timeout=180)
    found = re.search(r'<pre id="seen">(.*?)</pre>', result.stdout, re.DOTALL)
    assert found, f"the probe did not run: {result.stderr[-1500:]}"
    return json.loads(html_lib.unescape(found.group(1)))


def _ranking() -> pd.DataFrame:
    """Fig. 10B's table as the analysis makes it for 25 mazes: move forward often used (kept without
    ablation, importance 18), the turns ablated (importance 55 and 15), wait never used."""
    from grail.analysis.frequency import frequency_table
    from grail.analysis.ranking import rank_rules
    from grail.pddl.usage import rule_usage

    usage = rule_usage([["(move_forward)"] * 18 + ["(turn_left)"] * 3 + ["(turn_right)"] * 2] * 25,
                       ["move_forward", "turn_left", "turn_right", "wait"])
    scenarios = pd.DataFrame({"total_actions": [575.0, 875.0, 650.0], "solved": [25, 25, 25]},
                             index=["baseline", "no turn_left", "no turn_right"])
    return rank_rules(frequency_table(usage, None, 0.0), scenarios, 25, 1.0, 1.0, "percent")


def test_fig10b_shares_one_x_scale_and_states_why_rank_1_is_first(tmp_path: Path,
                                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    """Rank 1 (importance 18) sat above rank 2 (55) with no word why, and the two summed parts had their own scales."""
    from grail.analysis.ranking import ORDER_RULE, ranking_figure

    ranking = _ranking()
    assert ranking["rule"].tolist()[:2] == ["move_forward", "turn_left"]
    assert ranking["importance"].iloc[0] < ranking["importance"].iloc[1]  # the case a reader stumbles on
    made = _drawn(monkeypatch)
    ranking_figure(ranking, 1.0, 1.0, path=tmp_path / "fig10b_ranking.png", sensitivity_scale="percent")
    (fig,) = made
    frequency_panel, sensitivity_panel = fig.axes
    assert frequency_panel.get_xlim() == sensitivity_panel.get_xlim()
    assert frequency_panel.get_xlim()[1] > ranking["sensitivity"].max()  # the longest bar fits
    title = " ".join(fig._suptitle.get_text().split())
    assert "often-used rules that were not ablated rank first, whatever their importance" in title
    assert " ".join(ORDER_RULE.split()) in title
    labels = [t.get_text() for t in frequency_panel.get_yticklabels()]
    assert labels[-1] == "1. move_forward (often, not ablated)\nimportance 18"  # the top row, its reason beside it
    dividers = [line.get_ydata()[0] for line in frequency_panel.lines]
    assert dividers == [0.5, 2.5]  # wait | the two ablated turns | move forward (rows drawn bottom up)


def test_an_infinite_sensitivity_still_draws_fig10b(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A baseline of 0 actions makes any extra cost infinitely many percent: the bar runs to the axis' end."""
    import math

    from grail.analysis.ranking import ranking_figure

    ranking = _ranking()
    ranking.loc[ranking["rule"] == "turn_left", ["sensitivity", "importance"]] = math.inf
    made = _drawn(monkeypatch)
    ranking_figure(ranking, 1.0, 1.0, path=tmp_path / "fig10b_ranking.png", sensitivity_scale="percent")
    (fig,) = made
    assert math.isfinite(fig.axes[1].get_xlim()[1]) and " inf" in [t.get_text() for t in fig.axes[1].texts]


def test_fig6c_legend_names_the_blocked_cells(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from grail.sim import maze_world
    from grail.tasks.maze import Maze

    made = []
    monkeypatch.setattr(maze_world, "save_figure", lambda fig, path, rect=None: made.append(fig) or path)
    maze = Maze(4, 5, frozenset({(1, 1), (2, 3)}), (0, 0), (3, 4))
    driven = maze_world.ExecutionResult(True, (3, 4), "down", False, False, [(0, 0), (3, 4)],
                                        [(0.0, 0.0), (0.0, -3.0), (4.0, -3.0)], [])
    maze_world.path_figure(maze, driven, path=tmp_path / "fig6c_driven_path.png")
    (fig,) = made
    legend = fig.axes[0].get_legend()
    assert [t.get_text() for t in legend.get_texts()] == ["start", "goal", "driven path", "blocked cell"]


def _before_after_tasks() -> pd.DataFrame:
    from grail.analysis.prune import COMPARED

    rows = []
    for task, (before, after) in enumerate([(1.0, 0.8), (1.2, 0.9)]):
        row = {"task": f"maze{task}", "status_before": "solved", "status_after": "solved", "valid_after": True}
        for key, _ in COMPARED:
            row[f"{key}_before"], row[f"{key}_after"] = before * 10, after * 10
        rows.append(row)
    return pd.DataFrame(rows)


@pytest.mark.chromium
def test_a_reviewer_sees_the_figure_numbers_captions_and_every_config_row(tmp_path: Path) -> None:
    """The report of a run folder drawn by the stages' own figure functions, opened in Chromium."""
    from conftest import compose
    from omegaconf import OmegaConf

    from grail.analysis.prune import before_after_figure
    from grail.analysis.ranking import ranking_figure
    from grail.sim import maze_world
    from grail.tasks.maze import Maze

    run = tmp_path / "run"
    (run / "analysis").mkdir(parents=True)
    ranking_figure(_ranking(), 1.0, 1.0, path=run / "analysis" / "fig10b_ranking.png", sensitivity_scale="percent")
    before_after_figure(_before_after_tasks(), ["turn_right"], path=run / "analysis" / "fig10c_before_after.png")
    maze = Maze(4, 5, frozenset({(1, 1), (2, 3)}), (0, 0), (3, 4))
    driven = maze_world.ExecutionResult(True, (3, 4), "down", False, False, [(0, 0), (3, 4)],
                                        [(0.0, 0.0), (0.0, -3.0), (4.0, -3.0)], [])
    maze_world.path_figure(maze, driven, path=run / "fig6c_driven_path.png")
    config_yaml = OmegaConf.to_yaml(compose())  # the default run's config, as the pipeline writes config.yaml
    seen = seen_in_chromium(write_report(run, config_yaml, METRICS, "", ""), tmp_path)

    assert len(seen["decoded"]) == 3 and all(width > 0 for width in seen["decoded"])
    numbers = [caption.split(" ", 2)[:2] for caption in seen["captions"]]
    assert numbers == [["Fig.", "6C"], ["Fig.", "10B"], ["Fig.", "10C"]]  # every figure numbered, in order
    assert "often-used rules that were not ablated rank first" in seen["captions"][1]
    assert seen["captions"][2].startswith("Fig. 10C Before and after pruning")
    config = {part: (built_from, settings) for part, built_from, settings in seen["config"]}
    assert config["actuation"][0] == "ActuationSequence"
    assert "segments=[(action=still, duration_s=2.0" in config["actuation"][1] and "in all)]" in config["actuation"][1]
    assert "commands=(forward=(u=" in config["actuation"][1]
    assert "vsma=(TfidfVSMA)" in config["symbols"][1] and "candidates=(policy=" in config["symbols"][1]
    assert "channels=[u, v, w, wx, wy, wz]" in config["transform"][1]  # lists were left out too
    empty = [part for part, (built_from, settings) in config.items() if not settings.strip()]
    assert empty == []
