"""The colour-maze experiment (Fig. 11): colour mazes, GRAIL's white and inverted domains, Q-learning."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import build_part, compose, offline_client, on_warm_store, run_grail

from grail.commands.cli import precheck
from grail.stages.color_maze import QLearningConfig
from grail.errors import ConfigError, LLMError
from grail.experiments import qlearning
from grail.experiments.color_maze import run_color_maze_experiment
from grail.llm.client import LLMClient
from grail.offline.domain_skill import compose_domain
from grail.domain.generation import domain_prompt
from grail.pddl.parse import extract_pddl
from grail.tools.compose import fast_downward
from grail.pddl.validate import parse_problem_text
from grail.symbols.grounding import ChannelStats, GroundedSymbol, MotorPrimitive, identifier, load_symbols
from grail.tasks.color_maze import generate_color_mazes, off_colour

PROMPTS = Path(__file__).resolve().parents[1] / "prompts"
INFO = (PROMPTS / "color_maze_info.txt").read_text()
TEMPLATE = (PROMPTS / "domain.txt").read_text()
INVERT = (PROMPTS / "invert.txt").read_text()


def symbol(name: str, channel: str = "", mean: float = 0.0) -> GroundedSymbol:
    """A grounded symbol as the grounding stage writes it to symbols.json."""
    if not channel:
        return GroundedSymbol(0, name, identifier(name), "no motion: every velocity near zero", True, 100, [],
                              MotorPrimitive({}, 1.0, "null", "stand still for 1 s"))
    description, unit = {"u": ("x body axis linear velocity", "m/s"),
                         "wz": ("z body axis angular velocity", "rad/s")}[channel]
    meaning = f"{'positive' if mean > 0 else 'negative'} {description}, about {abs(mean):.2f} {unit} (sd 0.02)"
    kind = "rotation" if channel == "wz" else "translation"
    return GroundedSymbol(0, name, identifier(name), meaning, False, 100,
                          [ChannelStats(channel, description, unit, mean, 0.02, True)],
                          MotorPrimitive({channel: mean}, 2.0, kind, "one step"))


SYMBOLS = [symbol("stand still"), symbol("move forward", "u", 0.15), symbol("turn left", "wz", 0.78),
           symbol("turn right", "wz", -0.78)]


def client_for(tmp_path: Path, **offline: object) -> LLMClient:
    return offline_client(tmp_path / "cache", **offline)


SMALL = ("experiment=color_maze", "task.n=3")


def run_experiment(symbols, client: LLMClient, run_dir: Path):
    """The experiment as the color_maze stage runs it, on three colour mazes."""
    cfg = compose(*SMALL)
    return run_color_maze_experiment(symbols, client, fast_downward(workers=2), build_part("task", *SMALL), cfg.domain,
                                     cfg.color_maze, PROMPTS, run_dir)


# -- mazes ------------------------------------------------------------------------------------


def test_colour_mazes_are_seeded_and_have_a_white_and_a_black_path() -> None:
    mazes = generate_color_mazes(6, rows=10, cols=10, seed=4, min_distance=10)
    assert mazes == generate_color_mazes(6, rows=10, cols=10, seed=4, min_distance=10)
    assert mazes[0] != generate_color_mazes(1, rows=10, cols=10, seed=5, min_distance=10)[0]
    for m in mazes:
        edge = {(r, c) for r in range(10) for c in range(10) if r in (0, 9) or c in (0, 9)}
        assert m.cells_of("red") == edge
        inner_colours = {m.colour((r, c)) for r in range(10) for c in range(10) if (r, c) not in edge}
        assert inner_colours == {"white", "black", "green", "blue"}
        assert abs(m.start[0] - m.goal[0]) + abs(m.start[1] - m.goal[1]) >= 10
        assert m.path_length("white") is not None and m.path_length("black") is not None


def test_problem_states_the_colour_of_every_cell() -> None:
    maze = generate_color_mazes(1, rows=6, cols=6, seed=0, min_distance=4)[0]
    domain = compose_domain(domain_prompt(TEMPLATE, INFO, SYMBOLS, "grail_color_maze"))
    problem = parse_problem_text(build_part("task", "task=color_maze").problems(domain, [maze])[0])
    facts = {str(f) for f in problem.init}
    for r in range(6):
        for c in range(6):
            assert f"({maze.colour((r, c))} cell{r + 1:02d}{c + 1:02d})" in facts
    assert not any(f.startswith(("(open", "(blocked")) for f in facts)


def _qlearning(**changes: object) -> QLearningConfig:
    """The Q-learning settings of ``conf/color_maze/default.yaml``, some of them changed."""
    return QLearningConfig(**{**compose("+color_maze=default").color_maze.qlearning, **changes})


def test_bad_maze_settings_are_named_in_one_line() -> None:
    with pytest.raises(ConfigError, match=r"task.min_distance=50: must be in 1..14 for this grid") as info:
        generate_color_mazes(1, rows=10, cols=10, min_distance=50)
    assert "\n" not in str(info.value)
    with pytest.raises(ConfigError, match="epsilon_min=0.5 must be <= qlearning.epsilon_start=0.2"):
        qlearning.check_settings(_qlearning(epsilon_start=0.2, epsilon_min=0.5))


# -- the offline responder: the colour domain and its inversion ---------------------------------


def test_colour_domain_follows_the_human_rule() -> None:
    domain = compose_domain(domain_prompt(TEMPLATE, INFO, SYMBOLS, "grail_color_maze"))
    assert "(or (white ?to) (green ?to) (blue ?to))" in domain and ":disjunctive-preconditions" in domain
    black_rule = INFO.replace("Keep to white cells: the robot may only ever be in a white cell",
                              "Keep to black cells: the robot may only ever be in a black cell")
    assert "(or (black ?to) (green ?to) (blue ?to))" in compose_domain(domain_prompt(TEMPLATE, black_rule, SYMBOLS, "d"))


def test_inversion_edits_the_domain_in_the_conversation(tmp_path: Path) -> None:
    client = client_for(tmp_path)
    pasted = compose_domain(domain_prompt(TEMPLATE, INFO, SYMBOLS, "grail_color_maze")).replace(
        "(:action turn_left", "(:action spin_left")  # a domain it did not write: the edit follows the text
    reply = client.complete([{"role": "user", "content": f"Here is my domain:\n```pddl\n{pasted}```"},
                             {"role": "assistant", "content": "Understood."},
                             {"role": "user", "content": INVERT}]).text
    assert extract_pddl(reply).strip() == pasted.replace("(white ?to)", "(black ?to)").strip()
    other = client.complete([{"role": "user", "content": f"```pddl\n{pasted}```"},
                             {"role": "user", "content": INVERT.replace("black and white", "green and blue")}]).text
    assert "(or (white ?to) (blue ?to) (green ?to))" in other
    with pytest.raises(LLMError, match="without a PDDL domain"):
        client.complete([{"role": "user", "content": INVERT}])


# -- the experiment, end to end with the offline responder ---------------------------------------


@pytest.fixture(scope="module")
def experiment(tmp_path_factory: pytest.TempPathFactory):
    tmp = tmp_path_factory.mktemp("color")
    return run_experiment(SYMBOLS, client_for(tmp, domain_mistake="paren"), tmp / "run"), tmp / "run" / "color_maze"


def test_both_grail_plans_are_validated_and_on_the_right_colour(experiment) -> None:
    result, _ = experiment
    for phase, keep_to in ((result.white, "white"), (result.black, "black")):
        assert phase.keep_to == keep_to
        assert all(v is not None and v.valid for v in phase.validations)
        for maze, cells in zip(result.mazes, phase.cells):
            assert cells[0] == maze.start and cells[-1] == maze.goal
            assert off_colour(maze, cells, keep_to) == []
            assert {maze.colour(c) for c in cells[1:-1]} == {keep_to}
    assert result.white.llm_requests == 2  # the first domain had a mistake and was repaired once
    assert result.black.llm_requests == 1 and result.black.llm_tokens > 0  # the inversion: one follow-up turn
    assert result.metrics["color_inversion_changed_lines"] == 1
    assert result.metrics["color_grail_white_success_rate"] == result.metrics["color_grail_black_success_rate"] == 1.0


def test_qlearning_greedy_paths_keep_to_the_right_colour(experiment) -> None:
    result, _ = experiment
    for case, (keep_to, trainings) in result.qlearning.cases().items():
        for maze, t in zip(result.mazes, trainings):
            assert t.success and t.greedy_outcome == "goal", case
            assert t.greedy_cells[0] == maze.start and t.greedy_cells[-1] == maze.goal
            assert off_colour(maze, t.greedy_cells, keep_to) == []
            assert t.episodes == len(t.curve) and t.env_steps == t.curve["steps"].sum()
            assert t.curve["greedy_success"].iloc[-1] and not t.curve["greedy_success"].iloc[:-1].any()


def test_the_cost_of_adapting_is_measured_and_written(experiment) -> None:
    result, out = experiment
    m = result.metrics
    for case in ("first", "retrain", "scratch"):
        assert m[f"color_q_{case}_episodes_mean"] >= 1 and m[f"color_q_{case}_env_steps_mean"] >= 1
    assert m["color_grail_black_llm_requests"] == 1 and m["color_grail_black_planning_time_s"] > 0
    table = result.comparison.set_index("phase")
    assert table.loc["adapt: keep to black (retrain from white Q-table)", "episodes_mean"] == \
        m["color_q_retrain_episodes_mean"]
    for name in ("fig11ad_paths.png", "fig11e_learning_curves.png", "color_mazes.png", "comparison.csv",
                 "runs.csv", "learning_curves.csv", "domain_white.pddl", "domain_black.pddl", "inversion.diff",
                 "move_effects.json", "mazes/color00.json", "problems/color00.pddl", "plans/color00_black.plan"):
        assert (out / name).is_file(), name
    assert json.loads((out / "move_effects.json").read_text())["move_forward"]["up"] == [-1, 0, "up"]


def test_q_update_is_the_papers_rule_and_retraining_starts_from_the_old_table() -> None:
    # a corridor of three cells, one action: two steps to the goal
    forward = {h: ((0, 1, h) if h == "right" else (0, 0, h)) for h in ("up", "right", "down", "left")}
    task = qlearning.GridTask(1, 3, (0, 0), "right", (0, 2), frozenset(), frozenset(), ("forward",), {"forward": forward})
    settings = _qlearning(alpha=0.1, gamma=0.9, reward_step=-1.0, reward_goal=100.0)
    first = qlearning.train(task, settings, "seed")
    assert (first.success, first.episodes, first.env_steps) == (True, 1, 2)
    right = 1  # heading index of "right"
    # Q(s,a) += alpha * (r + gamma * max Q(s',.) - Q(s,a)), from zeros: -1 on the first cell, 100 into the goal
    assert first.q[0, 0, right, 0] == pytest.approx(0.1 * -1.0)
    assert first.q[0, 1, right, 0] == pytest.approx(0.1 * 100.0)
    again = qlearning.train(task, settings, "seed", q0=first.q)
    assert again.q[0, 0, right, 0] == pytest.approx(-0.1 + 0.1 * (-1.0 + 0.9 * 10.0 + 0.1))
    assert again.q[0, 1, right, 0] == pytest.approx(10.0 + 0.1 * (100.0 - 10.0))


# -- configuration and the app ----------------------------------------------------------------


def test_experiment_config_composes_and_is_checked() -> None:
    precheck(["experiment=color_maze"])
    with pytest.raises(ConfigError, match=r"color_maze.qlearning.alpha=0.0: must be > 0"):
        precheck(["experiment=color_maze", "color_maze.qlearning.alpha=0"])


@pytest.mark.slow
def test_with_the_symbols_of_a_whole_run(tmp_path: Path, warm_store: Path) -> None:
    outputs = on_warm_store(warm_store, tmp_path / "outputs")  # the run's answers from the warm store
    done = run_grail("experiment=symbols_only", "symbols.candidates.policy=sample", "tracking.enabled=false", "figures=false",
                     outputs=outputs)
    assert done.returncode == 0, done.stderr[-3000:]
    (run_dir,) = sorted(p for p in (outputs / "runs").glob("*/*") if p.is_dir())
    symbols = load_symbols(run_dir / "symbols.json")
    result = run_experiment(symbols, client_for(tmp_path), tmp_path / "run")
    assert all(result.white.successes) and all(result.black.successes)
    assert result.metrics["color_q_retrain_success_rate"] == 1.0
