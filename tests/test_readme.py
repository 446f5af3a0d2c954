"""README.md's commands, run as the README shows them: every README claim and example is a test that runs it.

The commands are read from the README's fenced code blocks (and a few from its prose, PROSE), and
EXAMPLES says how each one is run here: as written, plus the speed overrides named in SPEED (each
with why it leaves the example's point alone), or, where it needs what this machine lacks (an API
key, a Slurm or Ray cluster, the user's own log), what it does here instead and why. A command the
README gains or loses fails ``test_every_readme_command_is_covered`` until EXAMPLES says how to run
it. Where the README shows output, every line shown must appear in what the command prints
(``...`` elides; durations, absolute paths and run ids are not compared: no wall-clock asserts).

The full runs share two cores through a pool (``ran``): the ``make run`` example runs first on a
fresh response store, and the examples that send its prompts again read them from that store.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
import pytest
import warm_python
import yaml

from conftest import REPO, check_sweep_record

README = REPO / "README.md"
USER_DOCS = (README, REPO / "docs" / "server.md", REPO / "docs" / "cluster.md")  # their commands are run
DOCS = (*USER_DOCS, REPO / "CONTRIBUTING.md")  # the user's pages and the contributor's: links and paths checked
README_MAX_BYTES = 46_080  # 45 KiB: a README for users; CONTRIBUTING.md and docs/ hold the rest
COMMAND = re.compile(r"^(?:\$ )?(?:cd \S+ && )?(?:grail|grail-compare|grail-analyze|grail-server|make)(?: |$)")
MODULES = {"grail": "grail", "grail-compare": "grail.commands.compare", "grail-analyze": "grail.commands.analyze"}
ECHO_EXIT = '; echo "exit $?"'
FOUR_SYMBOLS = ("[0] 'stand still'", "[1] 'move forward'", "[2] 'turn left'", "[3] 'turn right'")
STORE = "llm.cache_dir=<store>"  # stands for the response store the make-run example filled
WARM = "llm.cache_dir=<warm store>"  # stands for a copy of the session's warm store (tests/conftest.py)

# Why each speed override leaves the example's point alone.
SPEED = {
    "task.n=3": "3 random mazes instead of 25: every stage still runs on real mazes",
    "execution.mazes=1": "1 plan driven in PyBullet instead of 2; the semantic check still drives every primitive "
                         "from every heading",
    "symbols.candidates.policy=sample": "25 phrases per cluster instead of one per observation, which the README "
                                        "says gives the same four symbols (its own example checks that)",
    "tracking.enabled=false": "no MLflow record (tests/test_tracking.py checks it); kept where the example is "
                              "about MLflow (the Optuna sweep that grail-compare reads) and for the submitit sweep, "
                              "whose record is checked here (tests/test_sweeps.py checks the other launchers')",
    "experiment=symbols_only": "stop after the grounded symbols, where the example's point is (clusters, "
                               "candidates, VSMA); the mistake examples run the whole pipeline",
    "figures=false": "no figures drawn where the example is not about one; they are checked where they are the "
                     "point: the make-run example (every file the README lists), the identity transform's Fig. 3B-D, "
                     "tests/test_figures_worker.py and tests/test_app.py",
    "hydra.sweeper.n_trials=2": "2 Optuna trials instead of 24: the sweep, its MLflow parent run and "
                                "grail-compare's table are the same machinery",
    STORE: "the prompts an earlier example asked are answered from its response store, not asked again; "
           "examples whose settings change the answers (a planted mistake, another log) ask their own",
    WARM: "25 phrases a cluster ask prompts the make-run example never asks (it labels all 1,500); they are "
          "answered from a copy of the warm store, made once per test session by a default run with "
          "symbols.candidates.policy=sample (tests/conftest.py warm_store)",
}
FULL = ("task.n=3", "execution.mazes=1", "tracking.enabled=false")
NO_FIGURES = ("figures=false",)


@dataclass(frozen=True)
class Example:
    """How one README command runs here.

    kind: ``run`` (the pipeline runs: slow, through the pool), ``refused`` (stops before any work
    with one ``grail: error:`` line: fast), ``make`` (the target must exist: ``make -n``),
    ``same`` (the same run as the command ``same_as``, whose output the README shows elsewhere), or
    ``server`` (one of the grail-server session's commands, run in order by tests/test_server.py).
    """

    kind: str
    why: str = ""  # for anything not run exactly as written: why, and what is checked instead
    extra: tuple[str, ...] = ()  # speed overrides appended, each in SPEED
    replace: tuple[tuple[str, str], ...] = ()  # placeholders and grid reductions, old -> new
    expect: tuple[str, ...] = ()  # what the README says it prints (in prose or the comment), besides shown output
    exit: int = 0
    env: tuple[tuple[str, str], ...] = ()
    elsewhere: bool = False  # run from a folder outside the checkout (``cd ~/somewhere && ...``)
    reads: str = ""  # the example whose outputs folder it reads (grail-compare after its sweep)
    same_as: str = ""
    check: "Callable[[Done], None] | None" = None  # a claim the README makes about what the run leaves


@dataclass
class Done:
    """A finished command: what it printed and where it wrote."""

    returncode: int
    stdout: str
    stderr: str
    outputs: Path
    cwd: Path

    @property
    def lines(self) -> list[str]:
        return [line.strip() for line in (self.stdout + "\n" + self.stderr).splitlines()]

    def run_folder(self) -> Path:
        (line,) = [line for line in self.stdout.splitlines() if line.strip().startswith("run folder:")]
        return Path(line.split("run folder:")[1].split()[0])

    def job_folders(self) -> list[Path]:
        return sorted((p for p in self.outputs.glob("multirun/*/*/*") if p.name.isdigit()), key=lambda p: int(p.name))


# --- claims about what a run leaves ------------------------------------------------------------------

def readme_file_table() -> list[tuple[str, str]]:
    """(file, what it is) rows of the README's table of the run folder."""
    rows = re.findall(r"^\| (`[^|]+`) \| ([^|]+) \|$", README.read_text(), re.MULTILINE)
    return [(name, what) for names, what in rows for name in re.findall(r"`([^`]+)`", names)]


def check_make_run(done: Done) -> None:
    dry = subprocess.run(["make", "-n", "run"], cwd=REPO, capture_output=True, text=True)
    assert dry.returncode == 0 and ".venv/bin/grail" in dry.stdout  # the command `make run` runs
    folder = done.run_folder()
    for name, what in readme_file_table():
        if "planner=generalized" in what or "experiment=color_maze" in what:
            continue  # written by those runs only (the generalized planner's example checks genplan/)
        assert (folder / name.rstrip("/")).exists(), f"the README lists {name} ({what}) in the run folder"


def check_genplan_folder(done: Done) -> None:
    """The planted mistake is debugged from the feedback; the dialogue and every program are kept."""
    folder = done.run_folder()
    assert any((folder / "genplan").iterdir())  # the dialogue, every program, results, feedback
    summary = json.loads((folder / "genplan" / "summary.json").read_text())
    assert summary["categories_fed_back"] == ["goal_not_reached"]
    assert "Failure category: goal not reached." in (folder / "genplan" / "round0_feedback.txt").read_text()
    assert "Changed: rewrote extract_plan" in (folder / "genplan" / "round1_reply.txt").read_text()
    evaluation = pd.read_csv(folder / "plans.csv")  # the generalized planner's plans, with Fast Downward's lengths
    assert len(evaluation) == 3 and evaluation["valid"].all()
    assert (evaluation["plan_length"] >= evaluation["optimal_length"]).all()
    assert "3/3 solved by generalized planner with validated plans" in done.stdout
    assert "accepted after 1 debug round(s)" in done.stdout


def check_arity_repair(done: Done) -> None:
    """The feedback names the planted arity mistake and the repaired domain is the one accepted."""
    folder = done.run_folder()
    attempts = folder / "domain_attempts"
    assert "arity 3 used with 2 arguments" in (attempts / "round0_errors.txt").read_text()
    assert (attempts / "round1_domain.pddl").read_text() == (folder / "domain.pddl").read_text()


def check_symbols_only(done: Done) -> None:
    folder = done.run_folder()
    assert (folder / "symbols.json").is_file() and not (folder / "domain.pddl").exists()


def check_sample(done: Done) -> None:
    candidates = pd.read_csv(done.run_folder() / "candidates.csv")
    assert candidates.groupby("cluster").size().tolist() == [25, 25, 25, 25]  # 100 calls, not 1,500


def check_identity(done: Done) -> None:
    (ari,) = re.findall(r"ARI vs commanded actions: ([0-9.]+)", done.stdout)
    assert round(float(ari), 2) == 0.66  # the README: 3 clusters, ARI 0.66
    folder = done.run_folder()
    assert (folder / "fig3bd_clustering.png").is_file()
    clusters = pd.read_csv(folder / "clusters.csv")
    assert clusters.loc[clusters["cluster"] >= 0, "cluster"].nunique() == 3  # moving forward merged with standing still


def check_jobs(count: int) -> Callable[[Done], None]:
    def check(done: Done) -> None:  # outputs/multirun/<date>/<time>/<n>, each a run of its own
        jobs = done.job_folders()
        assert [p.name for p in jobs] == [str(n) for n in range(count)]
        assert all((job / "symbols.json").is_file() for job in jobs)
    return check


def check_optuna(done: Done) -> None:
    """The search's result, and the sweep's MLflow record: a parent run with the search result, a child per trial."""
    from mlflow.tracking import MlflowClient

    from grail.tracking.tracker import PARENT_FILE

    check_jobs(2)(done)
    sweep, parent, children = check_sweep_record(done.outputs, 2)
    best = yaml.safe_load((sweep / "optimization_results.yaml").read_text())  # the best parameters
    assert set(best["best_params"]) == {"transform.k", "clustering.min_cluster_fraction",
                                        "clustering.cluster_selection_epsilon"}
    dbcv = [c.data.metrics["dbcv"] for c in children]
    assert best["best_value"] == pytest.approx(max(dbcv))  # the app returned dbcv to the sweeper
    assert parent.data.metrics["dbcv_max"] == pytest.approx(max(dbcv))
    logged = {a.path for a in MlflowClient(f"sqlite:///{done.outputs}/mlflow.db").list_artifacts(parent.info.run_id)}
    assert {"optimization_results.yaml", PARENT_FILE} <= logged  # the search result, on the parent run


def check_submitit(done: Done) -> None:
    """Each job a submitit job, its folder and its submitit log under the sweep folder, one MLflow parent run."""
    check_jobs(2)(done)
    sweep, parent, children = check_sweep_record(done.outputs, 2)
    assert parent.data.params["launcher"] == "submitit_local"  # the option chosen, not Hydra's class path
    assert list((sweep / ".submitit").glob("*/*_log.out"))  # submitit's own job logs, inside the sweep folder
    assert [c.data.params["transform.k"] for c in children] == ["3.0", "10.0"]


def check_compare(done: Done) -> None:
    table = pd.read_csv(done.cwd / "sweep.csv")
    assert len(table) == 2 and {"dbcv", "ari", "n_clusters"} <= set(table.columns)
    assert table["dbcv"].is_monotonic_decreasing and set(table["status"]) == {"FINISHED"}


def check_analyze(done: Done) -> None:
    assert (done.outputs / "analyze").is_dir() and list(done.outputs.glob("analyze/*/*/analysis/domain_pruned.pddl"))


# --- how each README command runs here ---------------------------------------------------------------

MAKE_RUN = "make run"
ARITY = "grail llm.offline.domain_mistake=arity"
OPTUNA = "grail -m hydra/sweeper=symbols_dbcv experiment=symbols_only sweep_metric=dbcv"
NO_TRACKING = ("tracking.enabled=false",)
CLUSTER_SWEEP = ("grail -m hydra/launcher=ray_cluster hydra.launcher.ray.init.address=127.0.0.2:6380 "
                 "tracking=mlflow_server tracking.tracking_uri=http://127.0.0.1:5000 llm.store=redis "
                 "llm.redis_url=redis://127.0.0.1:6379/0 experiment=symbols_only transform.k=3,10,30,100 "
                 "symbols.grounding.cell_size_m=1.0,0.5")
REPLAY_CSV = ('grail simulator=replay simulator.path=tests/data/example_odometry.csv "simulator.columns={t: '
              'time_ms, x: pos_x, y: pos_y, yaw: heading_deg, u: speed, wz: yaw_rate_dps}" simulator.units.time=ms '
              'simulator.units.angle=deg simulator.units.angular_velocity=deg/s simulator.label_column=action '
              'experiment=symbols_only')

NO_OPENAI_KEY = ("grail: error: llm.api_key_env: the environment variable OPENAI_API_KEY is not set; export it "
                 "with the API key of openai/gpt-4o")
REPAIRED_ONCE = "PDDL domain: actions move_forward, turn_left, turn_right; accepted after 1 repair round(s)"
NOTHING_ON_8000 = "grail: error: llm.api_base=http://127.0.0.1:8000/v1: nothing answers there (Connection refused)"

SERVER_SESSION = ("grail-server start", "grail experiment=symbols_only transform.k=3", "grail-server status",
                  "grail-server stop")
EXAMPLES: dict[str, Example] = {
    MAKE_RUN: Example("run", replace=((MAKE_RUN, "grail"),), check=check_make_run,
                      why="runs what `make run` runs (`make -n run` shows .venv/bin/grail) with this Python, "
                          "outputs in a temporary folder, on a fresh response store; progress bars (timings) off"),
    "make test": Example("make", why="the suite itself: running it inside a test would recurse"),
    "cd ~/somewhere && grail experiment=symbols_only symbols.candidates.policy=sample": Example(
        "run", extra=(*NO_TRACKING, *NO_FIGURES, WARM), elsewhere=True, expect=FOUR_SYMBOLS, check=check_symbols_only,
        why="from a temporary folder outside the checkout (tests/test_packaging.py does it from an installed wheel)"),
    'grail transform.k=-1; echo "exit $?"': Example("refused", exit=2),
    "grail simulator=nosuch": Example("refused", exit=2),
    "grail transform.kk=3": Example("refused", exit=2),
    "grail transform=identity": Example("run", extra=("experiment=symbols_only", "symbols.candidates.policy=sample",
                                                      *NO_TRACKING, STORE),
                                        expect=("clusters: 3", "(raw data: 3 clusters, 0% noise)"),
                                        check=check_identity),
    "grail symbols.candidates.policy=sample": Example("run", extra=("experiment=symbols_only", *NO_TRACKING,
                                                                     *NO_FIGURES, WARM),
                                                      expect=FOUR_SYMBOLS, check=check_sample),
    "grail symbols/vsma=embedding": Example("run", extra=("experiment=symbols_only", *NO_TRACKING, *NO_FIGURES, STORE),
                                            expect=FOUR_SYMBOLS),
    ARITY: Example("run", extra=(*FULL, "symbols.candidates.policy=sample"), expect=(REPAIRED_ONCE,),
                   check=check_arity_repair),
    "grail llm.offline.domain_mistake=arity ...": Example("same", same_as=ARITY),
    "make repairs": Example("make", why="25 feedback loops against a loopback server; tests/test_repairs.py checks "
                                        "every row of its table"),
    "grail experiment=symbols_only": Example(  # on the make-run example's store: the labelling is cached
        "run", extra=(*NO_TRACKING, *NO_FIGURES, STORE), expect=(*FOUR_SYMBOLS, "LLM: 0 calls, 60 cache hits"),
        check=check_symbols_only),
    "grail llm=openai": Example(
        "refused", exit=2, expect=(NO_OPENAI_KEY,),
        why="a real provider: no key and no network here (every *_API_KEY variable is removed, so it can never "
            "send a paid request); the OpenAI API itself is tested against a loopback server in "
            "tests/test_faults.py and tests/test_llm.py"),
    "grail llm=openai_compatible llm.api_base=http://127.0.0.1:8000/v1": Example(
        "refused", exit=2, expect=(NOTHING_ON_8000,),
        why="no server listens on :8000 here; with OPENAI_COMPATIBLE_API_KEY unset the one line is about the "
            "server, not a key (no key needed); tests/test_faults.py runs grail through a loopback server"),
    "grail llm=ollama": Example("refused", exit=2, why="no Ollama here: the README shows this refusal"),
    "grail planner=generalized llm.offline.genplan_mistake=goal": Example(
        "run", extra=(*FULL, "symbols.candidates.policy=sample"), check=check_genplan_folder),
    REPLAY_CSV: Example("run", extra=("symbols.candidates.policy=sample", *NO_TRACKING, *NO_FIGURES),
                        expect=("log tests/data/example_odometry.csv (csv): odometry 640 samples",
                                "ARI vs commanded actions: 0.")),
    "grail simulator=replay simulator.path=my_run.mcap simulator.odometry_topic=/odom "
    "simulator.cmd_vel_topic=/cmd_vel experiment=symbols_only": Example(
        "refused", exit=2, elsewhere=True, expect=("grail: error: my_run.mcap: no such file or folder",),
        why="my_run.mcap is the user's own log and the README ships none; tests/test_replay.py reads real MCAP "
            "files with /odom, /imu and /cmd_vel"),
    "grail -m transform.k=1,3,10,30 clustering.min_cluster_size=10,30 experiment=symbols_only": Example(
        "run", replace=(("transform.k=1,3,10,30", "transform.k=3,10"),
                        ("clustering.min_cluster_size=10,30", "clustering.min_cluster_size=10")),
        extra=(*NO_TRACKING, *NO_FIGURES, STORE), check=check_jobs(2),
        why="grid reduced to 2 jobs (k=3,10 at min_cluster_size=10)"),
    "grail -m hydra/launcher=joblib hydra.launcher.n_jobs=4 transform.k=1,3,10,30 clustering.min_cluster_size=10,30 "
    "experiment=symbols_only": Example(
        "run", replace=(("n_jobs=4", "n_jobs=2"), ("transform.k=1,3,10,30", "transform.k=3,10"),
                        ("clustering.min_cluster_size=10,30", "clustering.min_cluster_size=30")),
        extra=(*NO_TRACKING, *NO_FIGURES, STORE), check=check_jobs(2), why="grid reduced to 2 jobs on the machine's 2 cores"),
    "grail -m hydra/launcher=slurm hydra.launcher.partition=<partition> transform.k=1,3,10,30 ...": Example(
        "refused", exit=2, replace=(("<partition>", "debug"), ("...", "experiment=symbols_only")),
        expect=("grail: error: hydra/launcher=slurm: this machine is not a Slurm node (no srun on PATH)",),
        why="no Slurm here; hydra-submitit-launcher runs the same jobs in the submitit_local example"),
    "grail -m hydra/launcher=submitit_local transform.k=3,10 experiment=symbols_only": Example(
        "run", extra=(*NO_FIGURES, STORE), check=check_submitit),
    "grail -m hydra/launcher=ray_cluster hydra.launcher.ray.init.address=HEAD:PORT transform.k=1,3,10,30 ...":
        Example("refused", exit=2, replace=(("...", "experiment=symbols_only"),),
                expect=("grail: error: hydra.launcher.ray.init.address=HEAD:PORT: not HOST:PORT with a port number",),
                why="HEAD:PORT is a placeholder and no Ray cluster runs here; tests/test_cluster.py runs a sweep on a "
                    "two-node loopback cluster"),
    OPTUNA: Example("run", extra=("hydra.sweeper.n_trials=2", *NO_FIGURES, STORE), check=check_optuna),
    "grail-compare --sweep latest --metrics dbcv,ari,n_clusters --sort dbcv --csv sweep.csv": Example(
        "run", reads=OPTUNA, elsewhere=True, check=check_compare, why="on the Optuna example's sweep"),
    "make faults": Example("make", why="about 7 minutes; tests/test_faults.py runs its drills"),
    **{command: Example("server", why="the grail-server session, run in its order in a folder of its own by "
                                      "tests/test_server.py::test_the_readme_session_does_what_it_shows")
       for command in SERVER_SESSION},
    CLUSTER_SWEEP: Example(
        "refused", exit=2, env=(("RAY_AUTH_TOKEN", "0" * 64),),
        expect=("grail: error: hydra.launcher.ray.init.address=127.0.0.2:6380: no Ray head node answers there",),
        why="needs the Ray nodes, Redis and MLflow server the block starts first; tests/test_cluster.py starts them "
            "on loopback and runs this sweep"),
}

# Commands the docs' prose names (in backticks), run or checked as well.
PROSE: dict[str, Example] = {
    "grail-analyze DOMAIN.pddl PROBLEMS_DIR": Example(
        "run", replace=(("DOMAIN.pddl", "tests/data/gripper/domain.pddl"), ("PROBLEMS_DIR", "tests/data/gripper")),
        extra=NO_TRACKING, check=check_analyze, expect=("GRAIL analysis: 3 rule(s), 3 task(s)",),
        why="on the gripper domain of tests/data (tests/test_analysis.py checks its ranking against one worked out "
            "by hand)"),
    "stages=[simulate,symbols,execution]": Example(
        "refused", exit=2, expect=("'execution' needs a DomainOutcome (made by stage domain)",)),
    "planner.grounder=tree": Example("refused", exit=2, expect=("choose one of: grail, fast_downward",)),
    "make ui PORT=5001": Example("make", expect=("--port 5001",), why="a server that runs until stopped"),
    "make bench SECTIONS=speed": Example("make", expect=("grail.tools.bench speed",),
                                         why="minutes of timings; not run in tests"),
    **{f"make bench SECTIONS={section}": Example("make", expect=(f"grail.tools.bench {section}",),
                                                 why="minutes of timings; not run in tests")
       for section in ("grounders", "scale")},
    "make bench SECTIONS=fresh_test": Example("make", expect=("grail.tools.bench fresh_test",),
                                              why="a whole make test in a fresh clone (CONTRIBUTING.md); "
                                                  "not run in tests"),
}


# --- reading the README --------------------------------------------------------------------------------

@dataclass
class Shown:
    command: str
    output: list[str]


def fenced_blocks(text: str) -> list[list[str]]:
    blocks, current = [], None
    for line in text.splitlines():
        if line.startswith("```"):
            if current is None:
                current = []
            else:
                blocks.append(current)
                current = None
        elif current is not None:
            if current and current[-1].endswith("\\"):  # a continued command line
                current[-1] = current[-1][:-1].rstrip() + " " + line.strip()
            else:
                current.append(line)
    return blocks


def readme_commands() -> dict[str, list[str]]:
    """Every command in the user docs' fenced blocks (comment dropped) -> the output lines shown after it."""
    commands: dict[str, list[str]] = {}
    for block in (block for doc in USER_DOCS for block in fenced_blocks(doc.read_text())):
        current = None
        for line in block:
            if COMMAND.match(line):
                command = " ".join(re.sub(r"\s+#\s.*$", "", line.removeprefix("$ ")).split())
                current = commands.setdefault(command, [])
            elif current is not None and line.strip() and not line.lstrip().startswith("#"):
                current.append(line.strip())
    return commands


WILDCARDS = {  # what a shown line may differ in: name -> (as shown, as matched)
    "elided": (r"\.\.\.", ".*"),
    "duration": (r"(?<=in )\d+(?:\.\d+)? s\b", r"[0-9.]+ s"),
    "path": (r"(?<![\w.])/+work/main\S*", r"\S*"),  # where the README's runs were made
    "run_id": (r"\b[0-9a-f]{32}\b", "[0-9a-f]{32}"),
}


def shown_pattern(shown: str) -> re.Pattern:
    """A shown line as a pattern: ``...`` elides; durations, absolute paths and run ids may differ."""
    combined = "|".join(f"(?P<{name}>{shown_as})" for name, (shown_as, _) in WILDCARDS.items())
    parts, end = [], 0
    for match in re.finditer(combined, shown):
        parts += [re.escape(shown[end:match.start()]), WILDCARDS[match.lastgroup][1]]
        end = match.end()
    return re.compile("".join(parts) + re.escape(shown[end:]))


UNCHECKED = {  # lines of the make-run output not compared, and why
    r"^\.\.\. .*first time only": "make's own first-time install (make -n run shows it)",
    r"^\.venv/bin/grail$": "the command make runs (check_make_run asserts make -n run prints it)",
    r"\d+%\|": "progress bars carry timings; the tests run with progress=false",
}


def assert_shown(command: str, done: Done) -> None:
    """Every output line the README shows for ``command`` is among what it printed."""
    lines = done.lines
    missing = []
    for shown in readme_commands().get(command, []):
        if shown.startswith("exit ") and command.endswith(ECHO_EXIT):
            assert done.returncode == int(shown.split()[1])
            continue
        if any(re.search(rule, shown) for rule in UNCHECKED):
            continue
        pattern = shown_pattern(shown)
        if not any(pattern.search(line) for line in lines):
            missing.append(shown)
    assert not missing, f"{command}: the README shows lines it did not print:\n" + "\n".join(missing) + \
        "\n--- it printed:\n" + "\n".join(lines[-60:])


# --- running a command as the README writes it -----------------------------------------------------------

def user_env(extra: tuple[tuple[str, str], ...] = ()) -> dict[str, str]:
    """This environment without any API key (no example may send a paid request), plus the example's own."""
    env = {k: v for k, v in os.environ.items() if not k.endswith("_API_KEY")}
    return {**env, "LITELLM_LOCAL_MODEL_COST_MAP": "True", "MPLBACKEND": "Agg", **dict(extra)}


def argv(command: str, example: Example, outputs: Path, store: Path | None, warm: Path | None = None) -> list[str]:
    for old, new in example.replace:
        assert old in command, (command, old)
        command = command.replace(old, new)
    command = command.removesuffix(ECHO_EXIT).split(" && ")[-1]
    program, *words = shlex.split(command)
    if program == "make":
        return ["make", "-n", *words]
    flags = [w for w in words if w == "-m"]
    overrides = [w for w in words if w != "-m"]
    extra = [e.replace("<store>", str(store)).replace("<warm store>", str(warm)) for e in example.extra]
    assert all(e in SPEED or e.startswith("llm.cache_dir=") for e in example.extra), example.extra
    keys = {o.split("=")[0] for o in overrides}
    assert not keys & {e.split("=")[0] for e in extra}, f"{command}: an override would be given twice"
    if program == "grail":
        base = [f"paths.outputs={outputs}", "progress=false"]
    else:  # grail-compare and grail-analyze take the app's overrides after their own arguments
        base = [f"paths.outputs={outputs}"]
    return [sys.executable, "-m", MODULES[program], *flags, *overrides, *base, *extra]


def run_command(command: str, example: Example, workdir: Path, store: Path | None = None,
                outputs: Path | None = None, warm: Path | None = None) -> Done:
    workdir.mkdir(parents=True, exist_ok=True)
    outputs = outputs or workdir / "outputs"
    cwd = workdir if example.elsewhere else REPO
    done = warm_python.run(argv(command, example, outputs, store, warm), cwd=cwd, env=user_env(example.env),
                           timeout=600)
    return Done(done.returncode, done.stdout, done.stderr, outputs, cwd)


def example_of(command: str) -> Example:
    return EXAMPLES.get(command) or PROSE[command]


# --- the tests -------------------------------------------------------------------------------------------

def test_every_readme_command_is_covered() -> None:
    found = set(readme_commands())
    assert not found - set(EXAMPLES), f"README commands EXAMPLES does not say how to run: {found - set(EXAMPLES)}"
    assert not set(EXAMPLES) - found, f"EXAMPLES lists commands no longer in the README: {set(EXAMPLES) - found}"
    text = "\n".join(doc.read_text() for doc in DOCS)
    assert all(f"`{command}" in text for command in PROSE), [c for c in PROSE if f"`{c}" not in text]
    for command, example in {**EXAMPLES, **PROSE}.items():  # nothing is changed without a reason
        assert example.why or not (example.replace or example.elsewhere or example.kind == "make"), command
        assert example.kind != "same" or example.same_as in EXAMPLES


def make_commands() -> list[str]:
    return [c for c, e in {**EXAMPLES, **PROSE}.items() if e.kind == "make"]


@pytest.mark.parametrize("command", make_commands())
def test_make_targets_exist(command: str, tmp_path: Path) -> None:
    example = example_of(command)
    done = run_command(command, example, tmp_path)
    assert done.returncode == 0, done.stderr
    assert all(text in done.stdout for text in example.expect), done.stdout


def test_make_help_lists_the_targets_the_docs_name() -> None:
    done = subprocess.run(["make", "help"], cwd=REPO, capture_output=True, text=True)
    named = set(re.findall(r"`make (\w+)", "\n".join(doc.read_text() for doc in DOCS)))
    assert done.returncode == 0 and named, done.stderr
    listed = set(re.findall(r"^  make (\w+)", done.stdout, re.MULTILINE))
    assert named <= listed, f"named in the docs but not in make help: {named - listed}"


def anchor(heading: str) -> str:
    """A heading's link anchor, as GitHub makes it: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def prose(text: str) -> str:
    """The text outside fenced code blocks (output there may look like anything)."""
    return re.sub(r"(?ms)^```.*?^```", "", text)


@pytest.mark.parametrize("doc", DOCS, ids=lambda d: d.name)
def test_every_link_anchor_and_path_the_docs_name_exists(doc: Path) -> None:
    """A reader who follows a link, a table-of-contents entry or a path finds it: the docs match the tree."""
    text = doc.read_text()
    anchors = {anchor(h) for h in re.findall(r"^#+ (.+)$", prose(text), re.MULTILINE)}
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if target.startswith("http"):
            continue
        page, _, fragment = target.partition("#")
        assert not page or (doc.parent / page).exists(), f"{doc.name} links to {page}, which does not exist"
        assert not fragment or page or fragment in anchors, f"{doc.name} links to #{fragment}: no such heading"
    paths = set(re.findall(r"`((?:grail|conf|prompts|tests|docs)/[\w./*-]*)`", prose(text)))
    assert paths, f"{doc.name} names no path"
    missing = sorted(p for p in paths if not list(REPO.glob(p.rstrip("/"))))
    assert not missing, f"{doc.name} names paths that are not in the tree: {missing}"


def test_the_readme_is_user_documentation_with_a_table_of_contents() -> None:
    """What a newcomer opens first: within its size, a contents list linking every section, no diary."""
    text = README.read_text()
    assert len(text.encode()) <= README_MAX_BYTES, f"README.md is {len(text.encode())} bytes"
    contents = text.split("## Contents", 1)[1].split("\n## ", 1)[0]
    sections = [anchor(h) for h in re.findall(r"^## (.+)$", prose(text), re.MULTILINE) if h != "Contents"]
    linked = set(re.findall(r"\]\(#([^)]+)\)", contents))
    assert set(sections) <= linked, f"sections the contents do not list: {set(sections) - linked}"
    for doc in DOCS:
        words = prose(doc.read_text())
        diary = re.findall(r"\bsessions?\b|\bthis round\b|\b(?=[0-9a-f]*[a-f])(?=[0-9a-f]*\d)[0-9a-f]{7,12}\b|"
                           r"\b20\d\d-\d\d-\d\d\b", words, re.IGNORECASE)
        assert not diary, f"{doc.name} reads like a diary (git keeps the history): {diary}"


def refused_commands() -> list[str]:
    return [c for c, e in {**EXAMPLES, **PROSE}.items() if e.kind == "refused"]


@pytest.mark.parametrize("command", refused_commands())
def test_refused_examples_print_one_line_and_write_nothing(command: str, tmp_path: Path) -> None:
    example = example_of(command)
    if command in PROSE:  # an override the prose quotes: given to grail
        command = f"grail {command}"
    done = run_command(command, example, tmp_path)
    errors = [line for line in done.stderr.splitlines() if line.startswith("grail: error:")]
    assert done.returncode == example.exit and len(errors) == 1, done.stderr[-3000:]
    assert "Traceback" not in done.stderr
    assert all(text in errors[0] for text in example.expect), errors[0]
    assert_shown(command, done)
    assert not done.outputs.exists() or not any(done.outputs.rglob("*")), "written before refusing"


def run_commands() -> list[str]:
    return [c for c, e in {**EXAMPLES, **PROSE}.items() if e.kind == "run"]


@pytest.fixture(scope="module")
def ran(tmp_path_factory: pytest.TempPathFactory, warm_store: Path) -> Iterator[dict[str, Future]]:
    """Every ``run`` example through a pool of two: the make-run example first, on a fresh store."""
    root = tmp_path_factory.mktemp("readme")
    store = root / "0" / "outputs" / "llm_cache"  # the make-run example's store (llm.cache_dir's default)
    futures: dict[str, Future] = {}

    def job(number: int, command: str) -> Done:
        example = example_of(command)
        outputs = None
        if STORE in example.extra:
            futures[MAKE_RUN].result()  # its store is filled
        if example.reads:
            outputs = futures[example.reads].result().outputs
        warm = root / str(number) / "warm_store" if WARM in example.extra else None
        if warm is not None:
            shutil.copytree(warm_store, warm)
        return run_command(command, example, root / str(number), store, outputs, warm)

    commands = run_commands()
    # the make-run example first; then those that need no other example's results, so the pool is busy
    order = sorted(commands, key=lambda c: (c != MAKE_RUN, STORE in example_of(c).extra, bool(example_of(c).reads)))
    with ThreadPoolExecutor(max_workers=2) as pool:
        for number, command in enumerate(order):
            futures[command] = pool.submit(job, number, command)
        yield futures


@pytest.mark.slow
@pytest.mark.parametrize("command", run_commands())
def test_run_examples_do_what_the_readme_says(command: str, ran: dict[str, Future]) -> None:
    example = example_of(command)
    if command == "grail symbols/vsma=embedding" and importlib.util.find_spec("sentence_transformers") is None:
        pytest.fail("sentence-transformers is not installed: `make test` installs the embeddings extra")
    done = ran[command].result()
    assert done.returncode == 0, f"{command}\n{done.stderr[-4000:]}"
    assert "Traceback" not in done.stderr
    for text in example.expect:
        assert any(text in line for line in done.lines), f"{command}: no line with {text!r}\n{done.stdout[-3000:]}"
    assert_shown(command, done)
    for other, shown_by in EXAMPLES.items():  # output the README shows under another spelling of this command
        if shown_by.same_as == command:
            assert_shown(other, done)
    if example.check is not None:
        example.check(done)
