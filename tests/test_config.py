"""Bad configs stop before any work: one line naming the key, exit code 2, nothing left behind."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import run_grail

from grail.cli import precheck
from grail.errors import ConfigError

BAD = [
    ("transform.k=-1", "transform.k=-1.0: must be > 0"),
    ("clustering.min_cluster_size=1", "clustering.min_cluster_size=1: must be >= 2"),
    ("simulator=nosuch", "simulator=nosuch: no such option; choose one of: "),
    ("transform.kk=3", "transform.kk: unknown key in transform"),
    ("transform.k=abc", "transform.k=abc"),
    ("llm.offline.wrong_rate=1.5", "llm.offline.wrong_rate=1.5: must be <= 1"),
    ("transform.channels=[u,q]", "'q' is not one of: u, v, w, wx, wy, wz"),
    ("symbols.vsma=bag_of_words", "symbols.vsma='bag_of_words': choose one of: tfidf, embedding"),
    ("actuation.segments.0.action=jump", "actuation.segments[0].action='jump'"),
]


@pytest.mark.parametrize("override,message", BAD)
def test_bad_value_is_named_in_one_line(override: str, message: str) -> None:
    with pytest.raises(ConfigError) as info:
        precheck([override])
    text = str(info.value)
    assert message in text
    assert "\n" not in text


def test_every_value_of_a_sweep_is_checked() -> None:
    with pytest.raises(ConfigError, match=r"transform.k=-3.0: must be > 0"):
        precheck(["transform.k=1,10,-3", "clustering.min_cluster_size=10,30"])
    precheck(["transform.k=1,10", "clustering.min_cluster_size=10,30"])


def test_default_config_passes() -> None:
    precheck([])
    precheck(["transform=identity"])
    precheck(["transform=standard", "symbols.vsma=embedding"])


@pytest.mark.parametrize("override,message", [BAD[0], BAD[2], BAD[3]])
def test_command_line_exit_code_2_and_nothing_written(outputs: Path, override: str, message: str) -> None:
    result = run_grail(override, outputs=outputs, timeout=120)
    assert result.returncode == 2, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and message in lines[0], result.stderr
    assert list(outputs.iterdir()) == []  # no run folder, no MLflow store, no cache
