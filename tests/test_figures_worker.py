"""A run draws its figures in a worker process: the files are the same, errors still reach the run,
and the run's own process never loads matplotlib."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from grail.report import figures
from grail.report.drawer import FigureDrawer

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _table() -> pd.DataFrame:
    t = np.arange(0.0, 5.0, 0.05)
    return pd.DataFrame({"t": t, "u": np.sin(t), "wz": np.cos(t)})


def test_worker_draws_the_same_figure_as_a_plain_call(tmp_path: Path) -> None:
    inline = figures.trajectory_figure(_table(), ["u", "wz"], tmp_path / "inline.png")
    drawer = FigureDrawer(background=True)
    try:
        returned = drawer.draw(figures.trajectory_figure, _table(), ["u", "wz"], path=tmp_path / "worker.png")
        drawer.finish()
    finally:
        drawer.close()
    assert returned == tmp_path / "worker.png"
    assert returned.read_bytes() == inline.read_bytes()  # same function, same data, same pixels


def test_a_figure_that_fails_in_the_worker_raises_when_the_run_collects_it(tmp_path: Path) -> None:
    drawer = FigureDrawer(background=True)
    try:
        drawer.draw(figures.trajectory_figure, _table(), ["no_such_channel"], path=tmp_path / "bad.png")
        with pytest.raises(KeyError, match="no_such_channel"):
            drawer.finish()
    finally:
        drawer.close()
    assert not (tmp_path / "bad.png").exists()


RUN_AND_REPORT = """
import json, sys
from pathlib import Path
from grail import pipeline
from grail.tools.compose import compose
out = Path(sys.argv[1])
cfg = compose(f"paths.outputs={out}", "progress=false", "tracking.enabled=false", "experiment=symbols_only")
result = pipeline.run(cfg, out / "run")
print(json.dumps({"loaded": sorted(m for m in sys.modules if m.split(".")[0] == "matplotlib"),
                  "figures": sorted(str(p) for k, p in result.files.items() if str(p).endswith(".png"))}))
"""


def test_a_run_writes_every_figure_without_loading_matplotlib_itself(tmp_path: Path) -> None:
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
    done = subprocess.run([sys.executable, "-c", RUN_AND_REPORT, str(tmp_path)], capture_output=True, text=True,
                          env=env, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report["loaded"] == []
    names = {Path(p).name for p in report["figures"]}
    assert names == {"fig3a_trajectory.png", "fig3bd_clustering.png", "fig5a_candidates.png"}
    for path in report["figures"]:
        assert Path(path).read_bytes()[:8] == PNG_MAGIC
    assert (tmp_path / "run" / "report.html").read_text().count("data:image/png;base64,") == 3


def _draw_in_a_worker(folder: str) -> bytes:
    drawer = FigureDrawer(background=True)
    try:
        path = drawer.draw(figures.trajectory_figure, _table(), ["u", "wz"], path=Path(folder) / "job.png")
        drawer.finish()
    finally:
        drawer.close()
    return path.read_bytes()[:8]


def test_figures_are_drawn_from_a_joblib_worker(tmp_path: Path) -> None:
    """A joblib sweep job runs in a loky worker process, whose start method a spawned child cannot take over."""
    from joblib import Parallel, delayed

    heads = Parallel(n_jobs=2)(delayed(_draw_in_a_worker)(str(tmp_path / str(i))) for i in range(2)
                               if (tmp_path / str(i)).mkdir() is None)
    assert heads == [PNG_MAGIC, PNG_MAGIC]


def test_a_failed_run_leaves_no_half_written_figure(tmp_path: Path) -> None:
    drawer = FigureDrawer(background=True)
    drawer.draw(figures.trajectory_figure, _table(), ["u", "wz"], path=tmp_path / "a.png")
    drawer.close()  # the run failed before collecting: the figure is drawn whole or not at all
    assert [p.name for p in tmp_path.iterdir() if p.name != "a.png"] == []
    if (tmp_path / "a.png").exists():
        assert (tmp_path / "a.png").read_bytes()[:8] == PNG_MAGIC


def test_a_kept_figure_process_draws_the_next_runs_figures(tmp_path: Path) -> None:
    """A sweep job's drawer keeps its process for the next job of the same process (matplotlib imported once)."""
    first = FigureDrawer(background=True)
    first.draw(figures.trajectory_figure, _table(), ["u", "wz"], path=tmp_path / "job0.png")
    first.finish()
    worker = first.child_pid
    first.close(keep=True)
    second = FigureDrawer(background=True)
    try:
        second.draw(figures.trajectory_figure, _table(), ["u"], path=tmp_path / "job1.png")
        second.finish()
        assert second.child_pid == worker
    finally:
        second.close()
    assert (tmp_path / "job0.png").read_bytes().startswith(PNG_MAGIC)
    assert (tmp_path / "job1.png").read_bytes().startswith(PNG_MAGIC)
    assert not Path(f"/proc/{worker}").exists()  # the last drawer closed it (and reaped it)


def test_figures_false_draws_nothing_and_starts_no_figure_process(tmp_path: Path) -> None:
    """``figures=false`` (a sweep whose figures nobody will look at): no figure, no figure process, the
    report and the summary say so; everything else the run writes is there."""
    from conftest import run_grail

    drawer = FigureDrawer(background=True, enabled=False)
    drawer.start()
    assert drawer.draw(figures.trajectory_figure, _table(), ["u", "wz"], path=tmp_path / "a.png") is None
    files: dict[str, Path] = {}
    drawer.draw_into(files, "fig", figures.trajectory_figure, _table(), ["u", "wz"], path=tmp_path / "a.png")
    drawer.finish()
    assert drawer.child_pid is None and not (tmp_path / "a.png").exists()
    assert files == {}  # a stage lists only the files it wrote
    FigureDrawer().draw_into(files, "fig", figures.trajectory_figure, _table(), ["u", "wz"], path=tmp_path / "b.png")
    assert files == {"fig": tmp_path / "b.png"} and files["fig"].is_file()

    done = run_grail("figures=false", "experiment=symbols_only", "symbols.candidates.policy=sample",
                     "tracking.enabled=false", outputs=tmp_path / "outputs")
    assert done.returncode == 0, done.stderr[-2000:]
    (run_dir,) = (tmp_path / "outputs" / "runs").glob("*/*")
    assert not list(run_dir.rglob("*.png")) and (run_dir / "symbols.json").is_file()
    assert "This run produced no figures." in (run_dir / "report.html").read_text()
    assert "(report.html: every table on one page; figures=false: none drawn)" in done.stdout
