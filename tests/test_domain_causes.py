"""The domain checker names the cause where it can know it, and normalisation fixes the free slips.

Every domain here was written by hand the way language models err (tests/data/corpus/domains/),
none derived from the offline responder's output. Each goes straight to the checker
(:func:`grail.domain.generation.check_domain`, with Fast Downward and, where the meaning is at
stake, the simulator's semantic gate) or through the domain loop from a loopback OpenAI-compatible
server, and the first line of the feedback must name the cause, not a symptom further down.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from grail.domain.effects import plan_world_change
from grail.domain.generation import check_domain, domain_prompt, generate_domain
from grail.pddl.parse import extract_pddl
from grail.domain.normalize import normalize
from grail.tools.compose import drive, fast_downward
from grail.pddl.validate import parse_domain_text
from grail.stages.domain import SemanticGate
from grail.tasks.maze import MazeTask
from grail.templates import load_template
from grail.tools.compose import PROMPTS
from grail.tools.repairs import MutatingServer, default_symbols, first_domain_request, server_client

DOMAINS = Path(__file__).parent / "data" / "corpus" / "domains"
TASK = MazeTask(n=3, rows=6, cols=6, blocked_fraction=0.3, min_distance=None, goal_facing=False, seed=0,
                human_info="maze_info.txt", domain_name="grail_maze", training_size=6, training_blocked_fraction=0.3)

# corpus file -> the feedback's first line, from its start (the cause, where it is)
FIRST_LINES = {
    "01_duplicate_action.txt": "The action turn_left is defined 2 times (line 17, column 3 and line 26, column 3)",
    "02_domain_name.txt": "The domain is named maze-navigation, but the problems are written for the domain "
                          "grail_maze",
    "03_nbsp.txt": "Line 10, column 27: U+00A0 NO-BREAK SPACE, a character outside ASCII (PDDL is plain ASCII; Fast "
                   "Downward refuses the domain), in: :precondition (and (at<U+00A0>?from)",
    "04_zero_width.txt": "Line 18, column 16: U+200B ZERO WIDTH SPACE, an invisible character",
    "05_missing_requirement.txt": "The domain uses (when ...), which needs the requirement :conditional-effects, but "
                                  "its (:requirements ...) does not declare it",
    "06_swapped_arguments.txt": "Action move_forward uses (adjacent ?dir ?from ?to): argument 1, the parameter ?dir, "
                                "is of type direction, but adjacent takes a cell there",
    "07_untyped_constants.txt": "The constant(s) up left down right are declared without a type in a typed domain, "
                                "so they are objects, and an object is not a direction",
}


def symbols():
    return default_symbols()


def gate() -> SemanticGate:
    return SemanticGate.for_symbols(symbols(), drive())


def checked(text: str, gates=()) -> str | None:
    return check_domain(text, TASK.problems(text), fast_downward(workers=2), symbols(), TASK, gates=gates).errors


def corpus_domain(name: str) -> str:
    return extract_pddl((DOMAINS / name).read_bytes().decode())


@pytest.mark.parametrize("name", sorted(FIRST_LINES))
def test_the_first_line_names_the_cause(name: str) -> None:
    errors = checked(corpus_domain(name))
    assert errors is not None
    assert errors.splitlines()[0].startswith(FIRST_LINES[name]), errors


def test_fast_downwards_reason_is_on_the_first_line() -> None:
    text = corpus_domain("02_domain_name.txt").replace("maze-navigation", "grail_maze").replace(
        "(?from - cell ?to - cell ?dir - direction)", "(?from - cell ?from - cell ?dir - direction)")
    errors = checked(text)
    assert errors.splitlines()[0] == "Fast Downward rejected the domain on problem maze001: Undefined variable. Got: ?to"
    assert "TRANSLATE_INPUT_ERROR" in errors.splitlines()[1]


def test_a_construct_the_parser_refuses_for_its_requirement_is_named_with_where_it_is() -> None:
    text = corpus_domain("06_swapped_arguments.txt").replace("(adjacent ?dir ?from ?to) (open ?to))",
                                                             "(adjacent ?from ?to ?dir) (forall (?c - cell) (open ?c)))")
    first = checked(text).splitlines()[0]
    assert first.startswith("The domain does not parse: the domain uses (forall ...), which needs the requirement "
                            ":universal-preconditions"), first
    assert "line 10, column" in first


def test_the_null_action_is_one_of_the_robots_actions() -> None:
    """A stand_still that changes nothing is no mistake, though the prompt asks to leave it out."""
    text = corpus_domain("10_swapped_turns.txt").replace("(:action turn_left", "(:action stand_still\n    :parameters ()\n"
                                                         "    :precondition (and)\n    :effect (and))\n  (:action turn_x")
    text = text.replace("(:action turn_right", "(:action turn_left").replace("(:action turn_x", "(:action turn_right")
    assert checked(text, [gate()]) is None


def test_the_semantic_gate_refuses_a_move_that_opens_the_cell_ahead() -> None:
    errors = checked(corpus_domain("08_bulldozer.txt"), [gate()])
    first = errors.splitlines()[0]
    assert first.startswith("The domain's actions do what the robot does not in 4 case(s), first: move_forward from "
                            "cell0302 facing up, cell0202 open ahead and cell0102 blocked beyond it makes "
                            "(open cell0102) true and makes (blocked cell0102) false"), first
    assert "the simulator's walls never move" in first


def test_without_the_simulator_a_plan_through_a_wall_is_named_by_its_step() -> None:
    text = corpus_domain("08_bulldozer.txt")
    first = checked(text).splitlines()[0]
    assert first.startswith("Action move_forward changes the world: step "), first
    assert " makes (open cell" in first and "(blocked cell" in first
    domain = parse_domain_text(corpus_domain("10_swapped_turns.txt"))  # a wrong domain, but no wall moves
    problem = TASK.problems(corpus_domain("10_swapped_turns.txt"))[0]
    assert plan_world_change(domain, problem, ["(turn_left)", "(turn_right)"], "maze001") is None


def test_the_semantic_gate_refuses_a_move_that_may_cross_two_cells() -> None:
    """From the centre of the 3x3 maze the semantic check sees no second cell ahead; the probes do."""
    errors = checked(corpus_domain("09_leap.txt"), [gate()])
    assert errors.splitlines()[0] == (
        "The domain's actions do what the robot does not in 4 case(s), first: move_forward from cell0302 facing up, "
        "cell0202 open ahead and cell0102 open beyond it allows 2 outcomes (cell0102 facing up, cell0202 facing up); "
        "the robot, making the move the simulator saw its primitive make, ends in cell0202 facing up.")


def test_normalisation_names_each_step_and_the_result_is_accepted() -> None:
    reply = (DOMAINS / "11_formal_slips.txt").read_bytes().decode()
    assert "\r\n" in reply
    found = normalize(reply, "grail_maze")
    assert found.steps == [
        "line endings CR LF written as LF",
        "took the domain from code block 2 of 2",
        "dropped the text around the (define ...) form inside its code block",
        "U+00A0 NO-BREAK SPACE replaced by ' ', first at line 12, column 42",
        "U+200B ZERO WIDTH SPACE removed, first at line 20, column 22",
        "turned the '#' comment(s) on line(s) 2, 9 into ';' comments",
        "renamed the domain maze_robot to grail_maze, the name the problems use",
        "declared the requirement(s) the domain uses: :conditional-effects (when at line 16)",
    ]
    assert found.text.isascii() and "That is all" not in found.text
    assert checked(found.text, [gate()]) is None
    assert checked(extract_pddl(reply)) is not None  # as extracted without it, the checker refuses it


def test_normalisation_leaves_what_it_cannot_stand_in_for_to_the_checker() -> None:
    text = corpus_domain("02_domain_name.txt").replace("(at ?to)", "(at ?tö)")
    found = normalize(f"```pddl\n{text}```", "grail_maze")
    assert "?tö" in found.text
    assert checked(found.text).startswith("Line 11, column 41: U+00F6 LATIN SMALL LETTER O WITH DIAERESIS")


@pytest.mark.parametrize("normalizing", [True, False])
def test_the_domain_loop_with_and_without_normalisation(tmp_path: Path, normalizing: bool) -> None:
    """The same first reply, served from a loopback server: normalised, it costs no round and the steps are
    recorded; as it is, the checker's first line names its first slip and the loop pays rounds for it."""
    prompt = domain_prompt(load_template(PROMPTS, "domain.txt"), load_template(PROMPTS, TASK.human_info), symbols(),
                           TASK.domain_name)
    reply = (DOMAINS / "11_formal_slips.txt").read_bytes().decode()
    attempts = tmp_path / "domain_attempts"
    with MutatingServer(first_domain_request, lambda _: reply) as server:
        client = server_client(server, tmp_path / "cache")
        try:
            result = generate_domain(client, prompt, load_template(PROMPTS, "domain_repair.txt"), symbols(), TASK,
                                     fast_downward(workers=2), 1, attempts, gates=[gate()], normalizing=normalizing)
        except Exception as failed:  # noqa: BLE001 - the loop may end without a domain: the record says why
            result, error = None, str(failed)
    if normalizing:
        assert result is not None and result.repairs == 0
        assert (attempts / "round0_normalized.txt").read_text().splitlines()[-2:] == [
            "- renamed the domain maze_robot to grail_maze, the name the problems use",
            "- declared the requirement(s) the domain uses: :conditional-effects (when at line 16)"]
        assert "(domain grail_maze)" in (attempts / "round0_domain.pddl").read_text()
    else:
        assert not (attempts / "round0_normalized.txt").exists()
        first = (attempts / "round0_errors.txt").read_text().splitlines()[0]
        assert first.startswith("Line 12, column 42: U+00A0 NO-BREAK SPACE"), first
        assert result is None or result.repairs == 1, error


@pytest.mark.slow
@pytest.mark.parametrize("normalize", ["true", "false"])
def test_domain_normalize_through_the_command(outputs: Path, monkeypatch: pytest.MonkeyPatch, normalize: str) -> None:
    """``grail domain.normalize=...`` with a first reply holding a no-break space, from a loopback server."""
    from conftest import run_grail

    from grail.tools.fault_server import API_KEY_ENV, DRILL_KEY

    monkeypatch.setenv(API_KEY_ENV, DRILL_KEY)
    reply = (DOMAINS / "03_nbsp.txt").read_text()
    with MutatingServer(first_domain_request, lambda _: reply) as server:
        result = run_grail("llm=openai_compatible", f"llm.api_base={server.url}", "symbols.candidates.policy=sample",
                           "task.n=3", "execution.mazes=1", "figures=false", "tracking.enabled=false",
                           f"domain.normalize={normalize}", outputs=outputs)
    assert result.returncode == 0, result.stderr[-2000:]
    (attempts,) = (outputs / "runs").glob("*/*/domain_attempts")
    if normalize == "true":
        assert "accepted after 0 repair round(s)" in result.stdout
        assert ("  normalised before the check: U+00A0 NO-BREAK SPACE replaced by ' ', first at line 10, column 27"
                in result.stdout)
        assert (attempts / "round0_normalized.txt").is_file() and not (attempts / "round0_errors.txt").exists()
    else:
        assert "accepted after 1 repair round(s)" in result.stdout
        assert (attempts / "round0_errors.txt").read_text().startswith("Line 10, column 27: U+00A0 NO-BREAK SPACE")
        assert not list(attempts.glob("*_normalized.txt"))
