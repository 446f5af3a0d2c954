"""``grail --help`` and tab completion, answered without composing the config (fast), as a user sees them."""

from __future__ import annotations

import os
import subprocess
import sys

from conftest import REPO
import warm_python


def grail(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return warm_python.run([sys.executable, "-m", "grail", *args], cwd=REPO, env={**os.environ, **(env or {})},
                           timeout=120)


def complete(line: str) -> list[str]:
    done = grail("-sc", "query=bash", env={"COMP_LINE": line})
    assert done.returncode == 0, done.stderr
    return done.stdout.split()


def test_help_lists_the_groups_and_options_without_the_internal_schemas() -> None:
    done = grail("--help")
    assert done.returncode == 0 and "schema" not in done.stdout
    assert "is powered by Hydra" not in done.stdout and done.stdout.startswith("grail:")
    for group in sorted(p.name for p in (REPO / "conf").iterdir() if p.is_dir() and p.name != "hydra"):
        for option in (REPO / "conf" / group).glob("*.yaml"):
            line = next(line for line in done.stdout.splitlines() if line.strip().startswith(group + " "))
            assert option.stem in line, (group, option.stem)
    assert "grail experiment=symbols_only" in done.stdout  # the README's examples


def test_completion_offers_groups_options_and_the_keys_of_the_chosen_option() -> None:
    assert complete("grail tra") == ["tracking.", "tracking=", "transform.", "transform="]
    assert complete("grail transform=i") == ["transform=identity"]
    assert complete("grail transform.") == ["transform.k=", "transform.deadband=", "transform.channels=",
                                            "transform.scale=", "transform.scale_percentile="]
    assert complete("grail transform=identity transform.") == ["transform.channels="]  # the chosen option's keys
    assert "task.goal_facing=" in complete("grail task.go")
    assert complete("grail symbols.candidates.pol") == ["symbols.candidates.policy="]
    assert "experiment." not in complete("grail ")  # no option is chosen by default, so no keys


def test_completion_of_hydras_own_groups_and_keys_is_hydras() -> None:
    """``hydra/launcher=``, ``hydra/sweeper=`` and ``hydra.`` complete as stock Hydra completes them: the
    options Hydra's plugins bring beside GRAIL's own (conf/hydra/), and the keys of Hydra's config."""
    launchers = complete("grail hydra/launcher=")
    assert {"hydra/launcher=basic", "hydra/launcher=joblib", "hydra/launcher=submitit_local",
            "hydra/launcher=slurm", "hydra/launcher=ray_cluster"} <= set(launchers)
    assert {"hydra/sweeper=basic", "hydra/sweeper=optuna", "hydra/sweeper=symbols_dbcv"} <= set(
        complete("grail hydra/sweeper="))
    assert {"hydra.run.", "hydra.sweep.", "hydra.job.", "hydra.verbose="} <= set(complete("grail hydra."))
    assert complete("grail hydra.run.") == ["hydra.run.dir="]
    assert {"hydra.", "hydra/launcher=", "hydra/sweeper="} <= set(complete("grail "))  # offered beside GRAIL's
