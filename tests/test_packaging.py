"""`pip install .` as a user does it: a wheel built from the checkout, installed into a fresh venv,
runs from another folder with the configs and prompts it carries (not the checkout's)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest
from conftest import REPO

pytestmark = pytest.mark.slow
SOURCES = ("grail", "conf", "prompts", "setup.py", "pyproject.toml", "README.md")


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The wheel, built from a copy of the checkout's sources (a build writes build/ and egg-info)."""
    source = tmp_path_factory.mktemp("source")
    for name in SOURCES:
        src = REPO / name
        if src.is_dir():
            shutil.copytree(src, source / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            shutil.copy2(src, source / name)
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--quiet",
                    "-w", str(out), str(source)], check=True, capture_output=True, text=True)
    (built,) = out.glob("grail-*.whl")
    return built


def test_the_wheel_carries_every_config_and_prompt(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    for folder, pattern in (("conf", "**/*.yaml"), ("prompts", "*.txt")):
        expected = {f"grail/{folder}/{p.relative_to(REPO / folder).as_posix()}" for p in (REPO / folder).glob(pattern)}
        assert expected and expected <= names, sorted(expected - names)
    assert "grail/sim/models/diffdrive.urdf" in names


def test_installed_wheel_runs_from_another_folder(wheel: Path, tmp_path: Path) -> None:
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", "--quiet",
                    str(wheel)], check=True, capture_output=True, text=True)
    # the dependencies come from the test venv (not re-downloaded); a path in a .pth file is only
    # appended to sys.path, so the test venv's editable grail (its own .pth finder) is not loaded
    fresh_site = Path(subprocess.check_output([str(python), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                                              text=True).strip())
    (fresh_site / "deps_from_test_venv.pth").write_text(sysconfig.get_path("purelib") + "\n")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LITELLM_LOCAL_MODEL_COST_MAP")}
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"  # Fast Downward etc. found as installed

    where = subprocess.run([str(python), "-c", "import grail, grail.config as c; print(grail.__file__); "
                            "print(c.CONF_DIR); print(c.PROMPTS_DIR)"], cwd=elsewhere, env=env,
                           capture_output=True, text=True, check=True).stdout.split()
    for path in where:  # the installed copy, not the checkout
        assert Path(path).resolve().is_relative_to(fresh_site.resolve()), path

    result = subprocess.run([str(venv / "bin" / "grail"), "experiment=symbols_only", "symbols.candidates.policy=sample",
                             "progress=false"], cwd=elsewhere, env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "Primary config directory not found" not in result.stderr
    assert "GRAIL run finished" in result.stdout and "clusters: 4" in result.stdout
    assert "make ui" not in result.stdout  # no Makefile here: the summary names the installed command
    assert f"(grail-ui --store {elsewhere.resolve() / 'outputs' / 'mlflow.db'})" in result.stdout
    (run_dir,) = (p for p in (elsewhere / "outputs" / "runs").glob("*/*") if p.is_dir())
    assert (run_dir / "grail.log").is_file()  # the app is called grail, not cli
    assert (run_dir / "symbols.json").is_file()
    assert "${grail:prompts}" not in (run_dir / "config.yaml").read_text()
    assert str(fresh_site.resolve()) in (run_dir / ".hydra" / "hydra.yaml").read_text()  # Hydra read the packaged conf

    help_text = subprocess.run([str(venv / "bin" / "grail"), "--help"], cwd=elsewhere, env=env,
                               capture_output=True, text=True, check=True).stdout
    assert "experiment" in help_text and "schema" not in help_text
    ui_help = subprocess.run([str(venv / "bin" / "grail-ui"), "--help"], cwd=elsewhere, env=env,
                             capture_output=True, text=True, check=True).stdout
    assert ui_help.startswith("usage: grail-ui") and "outputs/mlflow.db" in ui_help


def test_tracked_config_is_not_git_ignored() -> None:
    ignored = subprocess.run(["git", "check-ignore", "-q", "conf/config.yaml"], cwd=REPO)
    assert ignored.returncode == 1  # 1: not ignored


def _declared() -> tuple[list, dict[str, list]]:
    """pyproject.toml's requirements: the dependencies, and each extra's."""
    import tomllib

    from packaging.requirements import Requirement

    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    return ([Requirement(r) for r in project["dependencies"]],
            {name: [Requirement(r) for r in reqs] for name, reqs in project["optional-dependencies"].items()})


def _name(dist: str) -> str:
    import re

    return re.sub(r"[-_.]+", "-", dist).lower()


def test_every_module_grail_imports_comes_from_a_declared_distribution() -> None:
    """A module GRAIL imports from a package it does not declare works only while something else pulls it
    in (``fast_downward.translate`` came with up-fast-downward, YAML with Hydra, lark with pddl)."""
    import ast
    import importlib.metadata

    core, extras = _declared()
    declared = {_name(r.name) for r in [*core, *(r for reqs in extras.values() for r in reqs)]}
    providers = importlib.metadata.packages_distributions()
    ours = {p.stem for p in (REPO / "grail").rglob("*.py")}  # (modules a child Python imports from its own folder)
    undeclared = {}
    for path in (REPO / "grail").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else (
                [node.module] if isinstance(node, ast.ImportFrom) and node.module and node.level == 0 else [])
            for top in {n.split(".")[0] for n in names} - set(sys.stdlib_module_names) - ours - {"grail", "conf"}:
                if not {_name(d) for d in providers.get(top, [])} & declared:
                    undeclared[top] = path.relative_to(REPO).as_posix()
    assert undeclared == {}


def test_the_constraints_file_pins_what_make_installs_within_pyproject_and_make_uses_it() -> None:
    core, extras = _declared()
    make = (REPO / "Makefile").read_text()
    test_extras = next(line.split(":=")[1].strip() for line in make.splitlines() if line.startswith("TEST_EXTRAS"))
    pins = {}
    for line in (REPO / "constraints.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, _, version = line.partition("==")
            pins[_name(name)] = version.strip()
    wanted = [*core, *(r for extra in test_extras.split(",") for r in extras[extra])]
    assert [str(r) for r in wanted if _name(r.name) not in pins] == []  # every requirement pinned
    assert [f"{r} != {pins[_name(r.name)]}" for r in wanted if not r.specifier.contains(pins[_name(r.name)],
                                                                                        prereleases=True)] == []
    dry = subprocess.run(["make", "-n", "-B", ".venv/.installed-run", ".venv/.installed-test"], cwd=REPO,
                         capture_output=True, text=True).stdout  # what the two installs run (-B: even when done)
    assert dry.count("-c constraints.txt") >= 2
