"""What a run's MLflow record shows a user: system tags, a telling name, few params, readable domains."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest
from conftest import REPO, compose, run_grail
from omegaconf import OmegaConf

from grail.tracking import KIND, KIND_TAG, MLflowTracker, flatten

DOMAIN = "; written by the LLM\n(define (domain grail_maze)\n  (:predicates (at ?c))\n)\n"


def _record(uri: str, run_id: str):
    from mlflow.tracking import MlflowClient

    client = MlflowClient(uri)
    return client, client.get_run(run_id)


def _artifacts(client, run_id: str, path: str = "") -> set[str]:
    found = set()
    for item in client.list_artifacts(run_id, path or None):
        found |= _artifacts(client, run_id, item.path) if item.is_dir else {item.path}
    return found


def test_record_has_system_tags_a_summary_param_and_text_domains(tmp_path: Path) -> None:
    cfg = compose()
    segments = OmegaConf.to_container(cfg.actuation.segments, resolve=True)
    params = flatten(OmegaConf.to_container(cfg, resolve=True))
    assert sum(k.startswith("actuation.segments.") for k in params) > 90  # what used to flood the params
    run_dir = tmp_path / "run"
    (run_dir / "domain_attempts").mkdir(parents=True)
    (run_dir / "problems").mkdir()
    (run_dir / "domain.pddl").write_text(DOMAIN)
    (run_dir / "domain_attempts" / "round0_domain.pddl").write_text(DOMAIN)
    (run_dir / "problems" / "maze_01.pddl").write_text("(define (problem maze_01) (:domain grail_maze))\n")

    uri = f"sqlite:///{tmp_path}/mlflow.db"
    tracker = MLflowTracker(tracking_uri=uri, experiment="grail")
    tracker.start(params, {"run_dir": str(run_dir)})
    tracker.log_artifacts(run_dir)
    tracker.end()
    client, run = _record(uri, tracker.run_id)

    logged = run.data.params
    assert not any(k.startswith("actuation.segments.") for k in logged)
    assert logged["actuation.segments"] == f"{len(segments)} items, 75.0 s in all (params/actuation.segments.json)"
    assert "transform.k" in logged and len(logged) < len(params) - 80
    stored = json.loads(Path(client.download_artifacts(tracker.run_id, "params/actuation.segments.json",
                                                       str(tmp_path))).read_text())
    assert stored == segments

    tags = run.data.tags
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=REPO, capture_output=True, text=True).stdout.strip()
    assert tags["mlflow.source.git.commit"] == head
    assert tags["grail.git_dirty"] in ("true", "false")
    assert tags["mlflow.source.type"] == "LOCAL" and tags["mlflow.source.name"] and tags["mlflow.user"]
    assert run.info.run_name == "defaults"  # no overrides outside the app

    artifacts = _artifacts(client, tracker.run_id)
    assert {"domain.pddl", "domain.pddl.txt", "domain_attempts/round0_domain.pddl.txt"} <= artifacts
    assert "problems/maze_01.pddl.txt" not in artifacts  # problems stay .pddl only
    text = Path(client.download_artifacts(tracker.run_id, "domain.pddl.txt", str(tmp_path / "dl"))).read_text()
    assert text == DOMAIN
    assert client.get_experiment_by_name("grail").tags[KIND_TAG] == KIND  # MLflow 3's UI opens on the runs


@pytest.mark.slow
def test_app_run_is_named_after_its_overrides(outputs: Path) -> None:
    result = run_grail("experiment=symbols_only", "symbols.candidates.policy=sample", "transform=identity",
                       outputs=outputs)
    assert result.returncode == 0, result.stderr[-2000:]
    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{outputs}/mlflow.db")
    (run,) = client.search_runs([client.get_experiment_by_name("grail").experiment_id])
    assert run.info.run_name == "experiment=symbols_only symbols.candidates.policy=sample transform=identity"
    assert run.data.tags["mlflow.source.name"] == "grail"
    (run_dir,) = (p for p in (outputs / "runs").glob("*/*") if p.is_dir())
    assert (run_dir / "grail.log").is_file() and not (run_dir / "cli.log").exists()
