"""Domain generation: the prompt from symbols, the offline responder's domain, extraction, repair."""

from __future__ import annotations

from pathlib import Path

import pytest

from grail.errors import PlanningError
from grail.llm.client import LLMClient
from conftest import build_part, offline_client
from grail.domain.generation import domain_prompt, extract_pddl, generate_domain
from grail.tools.compose import fast_downward
from grail.tasks.maze import Maze, generate_mazes
from grail.pddl.validate import parse_domain_text, parse_problem_text, successors
from grail.symbols.grounding import ChannelStats, GroundedSymbol, MotorPrimitive, identifier

PROMPTS = Path(__file__).resolve().parents[1] / "prompts"
TEMPLATE = (PROMPTS / "domain.txt").read_text()
REPAIR = (PROMPTS / "domain_repair.txt").read_text()
INFO = (PROMPTS / "maze_info.txt").read_text()
MAZES = build_part("task", "task.n=3", "task.rows=5", "task.cols=5", "task.min_distance=null")


def symbol(name: str, channel: str = "", mean: float = 0.0, unit: str = "m/s") -> GroundedSymbol:
    """A grounded symbol as the grounding stage writes it (meaning text from channel statistics)."""
    descriptions = {"u": "x body axis linear velocity", "v": "y body axis linear velocity",
                    "wz": "z body axis angular velocity"}
    if not channel:
        return GroundedSymbol(0, name, identifier(name), "no motion: every velocity near zero", True, 100, [],
                              MotorPrimitive({}, 1.0, "null", "stand still for 1 s"))
    sign = "positive" if mean > 0 else "negative"
    meaning = f"{sign} {descriptions[channel]}, about {abs(mean):.2f} {unit} (sd 0.02)"
    kind = "rotation" if channel == "wz" else "translation"
    stats = [ChannelStats(channel, descriptions[channel], unit, mean, 0.02, True)]
    return GroundedSymbol(0, name, identifier(name), meaning, False, 100, stats,
                          MotorPrimitive({channel: mean}, 2.0, kind, "x"))


FORWARD, LEFT, RIGHT = symbol("move forward", "u", 0.15), symbol("turn left", "wz", 0.78, "rad/s"), \
    symbol("turn right", "wz", -0.78, "rad/s")
STILL, BACKWARD = symbol("stand still"), symbol("move backward", "u", -0.15)


@pytest.fixture
def client(tmp_path: Path) -> LLMClient:
    return offline_client(tmp_path / "cache")


def ask(client: LLMClient, symbols: list[GroundedSymbol], info: str = INFO) -> str:
    reply = client.complete([{"role": "user", "content": domain_prompt(TEMPLATE, info, symbols, "grail_maze")}])
    return extract_pddl(reply.text)


def facing_after(domain_text: str, action: str, facing: str) -> set[str]:
    maze = Maze(3, 3, frozenset(), (1, 1), (0, 0), facing)
    problem = MAZES.problems(domain_text, [maze])[0]
    outcomes = successors(parse_domain_text(domain_text), parse_problem_text(problem), action)
    return {atom for _, state in outcomes for atom in state if atom.startswith(("(facing", "(at"))}


def test_the_prompt_has_the_symbols_and_the_human_information() -> None:
    prompt = domain_prompt(TEMPLATE, INFO, [FORWARD, STILL], "grail_maze")
    assert '- "move forward" [move_forward]: positive x body axis linear velocity, about 0.15 m/s' in prompt
    assert "null action" in prompt
    assert "(adjacent ?from - cell ?to - cell ?dir - direction)" in prompt and "Name the domain grail_maze" in prompt


def test_domain_follows_the_symbols(client: LLMClient) -> None:
    full = ask(client, [STILL, FORWARD, LEFT, RIGHT])
    names = {a.name for a in parse_domain_text(full).actions}
    assert names == {"move_forward", "turn_left", "turn_right"}  # the null action is left out
    # right-hand rule: a positive z rotation is counter-clockwise seen from above (up -> left)
    assert "(facing left)" in facing_after(full, "turn_left", "up")
    assert "(facing right)" in facing_after(full, "turn_right", "up")
    assert facing_after(full, "move_forward", "up") == {"(at cell0102)", "(facing up)"}

    fewer = ask(client, [FORWARD, LEFT])
    assert {a.name for a in parse_domain_text(fewer).actions} == {"move_forward", "turn_left"}

    with_back = ask(client, [FORWARD, BACKWARD, LEFT])
    assert facing_after(with_back, "move_backward", "up") == {"(at cell0302)", "(facing up)"}
    assert facing_after(with_back, "move_backward", "left") == {"(at cell0203)", "(facing left)"}


def test_domain_follows_the_human_information(client: LLMClient) -> None:
    info = INFO.replace("(open ?c - cell): cell ?c is open.", "(free ?c - cell): cell ?c is free.")
    domain = ask(client, [FORWARD, LEFT, RIGHT], info)
    assert "(free ?to)" in domain and "(open ?to)" not in domain


def test_left_turns_alone_still_solve_mazes(client: LLMClient) -> None:
    domain = ask(client, [FORWARD, LEFT])
    mazes = generate_mazes(n=3, rows=6, cols=6, seed=3)
    results = fast_downward().solve_many(domain, MAZES.problems(domain, mazes), progress=False)
    assert all(r.solved for r in results)
    assert all("turn_right" not in " ".join(r.plan) for r in results)


def test_extract_pddl() -> None:
    body = "(define (domain d) (:action a :parameters () :effect (and)))"
    assert extract_pddl(f"Sure!\n```pddl\n{body}\n```\nDone.") == body
    assert extract_pddl(f"Here it is: {body}") == body
    with pytest.raises(PlanningError, match="no PDDL domain"):
        extract_pddl("I would write a move action and two turns.")


def arc(name: str, wz: float, seconds: float) -> GroundedSymbol:
    """A forward-and-turning symbol as the grounding writes it for actuation=arcs."""
    meaning = (f"positive x body axis linear velocity, about 0.15 m/s (sd 0.02); {'positive' if wz > 0 else 'negative'} "
               f"z body axis angular velocity, about {abs(wz):.2f} rad/s (sd 0.05)")
    stats = [ChannelStats("u", "x body axis linear velocity", "m/s", 0.15, 0.02, True),
             ChannelStats("wz", "z body axis angular velocity", "rad/s", wz, 0.05, True)]
    return GroundedSymbol(0, name, identifier(name), meaning, False, 100, stats,
                          MotorPrimitive({"u": 0.15, "wz": wz}, seconds, "combined", "a 90 degree turn"))


FORWARD_1M = GroundedSymbol(0, "move forward", "move_forward", FORWARD.meaning, False, 100, FORWARD.channels,
                            MotorPrimitive({"u": 0.15}, 6.67, "translation", "one cell (1 m)"))


def test_a_combined_motion_is_composed_from_its_numbers(client: LLMClient) -> None:
    """An arc of radius 0.38 m ends inside its own cell facing a quarter turn away: a change of facing."""
    domain = ask(client, [FORWARD_1M, LEFT, RIGHT, arc("veer left", 0.40, 3.93), arc("veer right", -0.40, 3.93)])
    assert "(facing left)" in facing_after(domain, "veer_left", "up")
    assert facing_after(domain, "veer_left", "up") == {"(at cell0202)", "(facing left)"}
    assert facing_after(domain, "veer_right", "up") == {"(at cell0202)", "(facing right)"}
    # A wide arc (radius 1.5 m) would end two cells away: no action of the grid says that; the reply says so.
    prompt = domain_prompt(TEMPLATE, INFO, [FORWARD_1M, LEFT, arc("sweep left", 0.10, 15.7)], "grail_maze")
    reply = client.complete([{"role": "user", "content": prompt}]).text
    assert "Left out: sweep_left: it ends neither in its own cell nor in the cell ahead" in reply
    assert "(:action sweep_left" not in extract_pddl(reply)


def test_a_left_handed_frame_and_other_units_are_read_not_ignored(client: LLMClient) -> None:
    left_handed = INFO + "\nThe body frame is left-handed, with z pointing up."
    domain = ask(client, [FORWARD_1M, LEFT], left_handed)
    assert "(facing right)" in facing_after(domain, "turn_left", "up")  # positive z is clockwise there
    degrees = symbol("turn left", "wz", 45.0, "deg/s")
    assert "(facing left)" in facing_after(ask(client, [FORWARD_1M, degrees]), "turn_left", "up")
    with pytest.raises(Exception, match="'rpm', a unit I cannot read"):
        ask(client, [FORWARD_1M, symbol("turn left", "wz", 7.5, "rpm")])


def test_a_symbol_left_out_with_a_reason_is_named_in_the_result(tmp_path: Path) -> None:
    client = offline_client(tmp_path / "cache")
    symbols = [STILL, FORWARD_1M, LEFT, RIGHT, arc("sweep left", 0.10, 15.7)]
    result = generate_domain(client, domain_prompt(TEMPLATE, INFO, symbols, "grail_maze"), REPAIR, symbols,
                             MAZES, fast_downward(), 3, tmp_path / "attempts")
    assert result.repairs == 0 and "sweep left" not in result.action_map
    assert result.left_out["sweep left"].startswith("it ends neither in its own cell nor in the cell ahead")
    # the accepted domain's plans come with their replays by the validator (the domain stage reports these)
    from grail.stages.domain import check_plans

    assert len(result.validations) == len(result.plans) == len(MAZES.problems(result.domain_text))
    assert result.validations == check_plans(result.domain_text, MAZES.problems(result.domain_text), result.plans)
    assert all(v is not None and v.valid for v in result.validations)


def test_the_semantic_gate_runs_beside_the_planner_whose_verdict_comes_first(client: LLMClient) -> None:
    """check_domain runs the gates while Fast Downward plans: a gate's complaint or crash counts only
    for a domain the planner accepts; for one it rejects, the LLM hears the planner's error."""
    from grail.domain.generation import check_domain

    domain = ask(client, [FORWARD, LEFT, RIGHT, STILL])
    problems = MAZES.problems(domain)
    symbols = [FORWARD, LEFT, RIGHT, STILL]
    seen: list[str] = []

    def complains(text: str) -> str:
        seen.append(text)
        return "the robot turns the other way"

    def crashes(text: str) -> str:
        raise RuntimeError("the simulator fell over")

    planner = fast_downward(workers=1)
    feedback, results, _ = check_domain(domain, problems, planner, symbols, MAZES, gates=[complains])
    assert feedback == "the robot turns the other way" and seen == [domain]
    assert len(results) == len(problems) and all(r.solved for r in results)
    with pytest.raises(RuntimeError, match="the simulator fell over"):
        check_domain(domain, problems, planner, symbols, MAZES, gates=[crashes])
    broken = [problems[0].replace("(:init", "(:init (at nowhere)", 1), *problems[1:]]  # an undeclared object
    feedback, _, _ = check_domain(domain, broken, planner, symbols, MAZES, gates=[crashes, complains])
    assert feedback.startswith("Fast Downward rejected the domain on problem") and "nowhere" in feedback
