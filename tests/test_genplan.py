"""The generalized planner: an LLM-written program, debugged with the validator's feedback, solves the mazes.

A program broken outside the responder (a loopback server, as in tests/test_repairs.py) or by the
responder's own ``genplan_mistake`` switch (its first program only) must be fed back with its
category and evidence and fixed from that evidence alone; the final program must give valid plans
on every training and evaluation maze, as short as Fast Downward's optimal ones.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from grail.commands.cli import precheck
from grail.errors import ConfigError, PlanningError
from grail.llm.client import LLMClient
from grail.offline.genplan_domain import read_domain
from grail.offline.genplan_program import program
from grail.offline.genplan_skill import answer_conversation
from grail.pddl.fast_downward import FastDownward, PlanResult
from grail.tools.compose import fast_downward
from conftest import build_part, compose, offline_client
from grail.pddl.genplan import CATEGORIES, GeneralizedPlanner, extract_program
from grail.pddl.planner import PlannerSession
from grail.tasks.maze import generate_mazes
from grail.pddl.usage import rule_usage
from grail.tools.mutations import PROGRAM_MUTATIONS, program_reply
from grail.tools.repairs import MutatingServer, first_code_request, program_of, server_client
from grail.pddl.validate import parse_domain_text, parse_problem_text, validate_plan

REPO = Path(__file__).resolve().parents[1]
PROMPTS = REPO / "prompts"
# The reference maze domain: actions move / turnright / turnleft, disjunctive preconditions.
DOMAIN_TEXT = (Path(__file__).parent / "data" / "maze_domain.pddl").read_text()
# What each category's feedback must show (from the failing program, the sandbox and the validator).
EVIDENCE = {
    "syntax_error": ["SyntaxError: expected ':'", 'File "program.py", line', "def apply_effects"],
    "exception": ["ValueError: too many values to unpack", ", in read_problem"],
    "timeout": ["did not return within 1 s", ", in search"],
    "ill_formed_step": ["unknown object ?from", "(move <cell> <cell> <direction>)"],
    "inapplicable_step": ["cannot be applied: its precondition (adjacent ", " is false"],
    "goal_not_reached": ["do not hold", "the goal atom(s) (at cell"],
}

BLOCKS = """(define (domain blocks)
  (:requirements :strips :typing)
  (:types block)
  (:predicates (on ?x - block ?y - block) (ontable ?x - block) (clear ?x - block) (handempty) (holding ?x - block))
  (:action pick-up :parameters (?x - block)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (holding ?x) (not (ontable ?x)) (not (clear ?x)) (not (handempty))))
  (:action put-down :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (ontable ?x) (clear ?x) (handempty) (not (holding ?x))))
  (:action stack :parameters (?x - block ?y - block)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (on ?x ?y) (clear ?x) (handempty) (not (holding ?x)) (not (clear ?y))))
  (:action unstack :parameters (?x - block ?y - block)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (on ?x ?y)) (not (clear ?x)) (not (handempty)))))
"""
BLOCKS_PROBLEMS = [
    """(define (problem invert) (:domain blocks) (:objects a b c - block)
  (:init (on a b) (on b c) (ontable c) (clear a) (handempty))
  (:goal (and (on c b) (on b a))))""",
    """(define (problem tower) (:domain blocks) (:objects a b c d - block)
  (:init (ontable a) (ontable b) (ontable c) (ontable d) (clear a) (clear b) (clear c) (clear d) (handempty))
  (:goal (and (on a b) (on b c) (on c d))))""",
]


def client_for(tmp_path: Path, mistake: str) -> LLMClient:
    return offline_client(tmp_path / "cache", genplan_mistake=mistake)


BY_KIND = {m.kind: m for m in PROGRAM_MUTATIONS}
SIMPLE = build_part("task", "task.domain_name=simple_maze")  # mazes for the reference domain's name


def planner(max_debug: int = 6) -> GeneralizedPlanner:
    return build_part("planner", "planner=generalized", f"planner.max_debug={max_debug}", "planner.n_training=2",
                      "planner.time_limit_s=1.0", "planner.workers=1")


def training_problems() -> list[str]:
    return SIMPLE.problems(DOMAIN_TEXT, SIMPLE.training_instances(2))


@pytest.fixture(scope="module")
def evaluation() -> tuple[list[str], list[PlanResult]]:
    """Six random 10x10 mazes (start and goal in opposite corners) and Fast Downward's optimal plans."""
    problems = SIMPLE.problems(DOMAIN_TEXT, generate_mazes(6, 10, 10, 0.3, seed=3, min_distance=18))
    return problems, fast_downward(workers=2).solve_many(DOMAIN_TEXT, problems, progress=False)


def test_a_program_broken_outside_the_responder_is_debugged_and_solves_every_maze(
        tmp_path: Path, evaluation: tuple[list[str], list[PlanResult]]) -> None:
    """The first program comes from a loopback server that breaks the responder's own (tests/test_repairs.py
    covers every kind); the debugging sees only the conversation."""
    problems, fd = evaluation
    planner_ = planner()
    out = tmp_path / "genplan"
    server = MutatingServer(first_code_request, lambda reply: program_reply(
        BY_KIND["inapplicable_step"].apply(program_of(reply))))
    with server:
        client = server_client(server, tmp_path / "cache")
        preparation = planner_.prepare(DOMAIN_TEXT, training_problems(), PlannerSession(client, PROMPTS, out))
    assert server.mutated == 1
    results = planner_.solve_many(DOMAIN_TEXT, problems)

    synthesis = planner_.synthesis
    assert synthesis.categories == ["inapplicable_step"]
    assert all(o.solved for o in synthesis.attempts[-1].outcomes)  # every training maze
    domain = parse_domain_text(DOMAIN_TEXT)
    assert all(r.solved for r in results)
    for problem, result in zip(problems, results):
        assert validate_plan(domain, parse_problem_text(problem), result.plan).valid
    assert [len(r.plan) for r in results] == [len(r.plan) for r in fd]  # breadth-first: optimal too
    assert preparation.metrics["genplan_debug_rounds"] == 1
    assert "accepted after 1 debug round(s)" in preparation.summary[0]
    feedback = (out / "round0_feedback.txt").read_text()
    assert f"Failure category: {CATEGORIES['inapplicable_step']}." in feedback
    for text in EVIDENCE["inapplicable_step"]:
        assert text in feedback, feedback
    note = (out / "round1_reply.txt").read_text().splitlines()[0]
    assert "category inapplicable step; it points at bindings, successors, apply_effects" in note
    assert "Changed: rewrote bindings" in note
    assert (out / "accepted_program.py").read_text() == synthesis.program
    assert len(list((out / "training").glob("train*.pddl"))) == 2
    summary = json.loads((out / "summary.json").read_text())
    assert summary["categories_fed_back"] == ["inapplicable_step"] and summary["sandbox"]["separate_process"]

    # The plans feed rule usage exactly as Fast Downward's do.
    actions = sorted(str(a.name) for a in domain.actions)
    usage = rule_usage([r.plan for r in results], actions)
    assert usage.loc["total steps", "total"] == sum(len(r.plan) for r in fd)


def test_a_single_mistake_is_fed_back_once_and_fixed(tmp_path: Path) -> None:
    planner_ = planner(max_debug=1)
    training = training_problems()
    synthesis = planner_.synthesize(DOMAIN_TEXT, training, client_for(tmp_path, "inapplicable"), PROMPTS,
                                    tmp_path / "gp")
    assert synthesis.categories == ["inapplicable_step"] and synthesis.debug_rounds == 1
    accepted = json.loads((tmp_path / "gp" / "round1_results.json").read_text())
    assert [r["valid"] for r in accepted] == [True] * len(training)


def test_no_working_program_within_the_rounds_is_a_planning_error(tmp_path: Path) -> None:
    planner_ = planner(max_debug=0)
    training = training_problems()
    with pytest.raises(PlanningError) as info:
        planner_.synthesize(DOMAIN_TEXT, training, client_for(tmp_path, "syntax"), PROMPTS, tmp_path / "gp")
    message = str(info.value)
    assert "\n" not in message and "after 0 debug round(s)" in message and "(failures: syntax error)" in message
    assert sorted(p.name for p in (tmp_path / "gp").glob("round*_program.py")) == ["round0_program.py"]


def test_the_fix_follows_the_feedback_not_the_known_mistake() -> None:
    request = "Please summarize the domain.\n```pddl\n" + DOMAIN_TEXT + "```\n"
    broken = program(read_domain(request), frozenset({"goal"}))
    conversation = [{"role": "user", "content": request}, {"role": "assistant", "content": "summary"},
                    {"role": "user", "content": "Write def get_plan(objects, init, goal)."},
                    {"role": "assistant", "content": f"```python\n{broken}```"}]
    misleading = "Failure category: syntax error.\nCorrect the program."  # points at no function
    reply = answer_conversation([*conversation, {"role": "user", "content": misleading}], "goal")
    assert extract_program(reply) == broken and "do not see what to change" in reply
    honest = "Failure category: goal not reached.\nThe goal atom(s) (at cell0303) do not hold.\nCorrect the program."
    fixed = extract_program(answer_conversation([*conversation, {"role": "user", "content": honest}], "goal"))
    assert fixed is not None and fixed != broken and "path[1:-1]" not in fixed


def test_the_program_is_written_from_the_domain_it_is_given(tmp_path: Path) -> None:
    """Another domain (blocks world) gives another program, and its plans are valid too."""
    planner_ = planner(max_debug=0)
    synthesis = planner_.synthesize(BLOCKS, BLOCKS_PROBLEMS, client_for(tmp_path, "none"), PROMPTS, tmp_path / "gp")
    assert "'pick-up'" in synthesis.program and "move" not in synthesis.program
    strategy = (tmp_path / "gp" / "strategy.txt").read_text()
    assert "- unstack (?x - block ?y - block): it needs (and (on ?x ?y) (clear ?x) (handempty))" in strategy
    domain = parse_domain_text(BLOCKS)
    outcomes = planner_.solve(synthesis.program, domain, [parse_problem_text(p) for p in BLOCKS_PROBLEMS])
    assert [len(o.plan or ()) for o in outcomes] == [6, 6] and all(o.solved for o in outcomes)


def test_planner_generalized_is_a_config_option_and_bad_values_are_named() -> None:
    from hydra.utils import instantiate

    cfg = compose("planner=generalized", "planner.max_debug=2")
    built = instantiate(cfg.planner)
    assert isinstance(built, GeneralizedPlanner) and built.max_debug == 2
    validator = instantiate(cfg.validator)  # a part of its own, whatever the planner
    assert isinstance(validator, FastDownward) and validator.search == "astar(hmax())"
    for override, message in (("planner.max_debug=-1", "planner.max_debug=-1: must be >= 0"),
                              ("planner.time_limit_s=0", "planner.time_limit_s=0.0: must be > 0")):
        with pytest.raises(ConfigError) as info:
            precheck(["planner=generalized", override])
        assert message in str(info.value) and "\n" not in str(info.value)
    with pytest.raises(ConfigError, match=r"llm.offline.genplan_mistake='often': choose one of: none, syntax"):
        precheck(["llm.offline.genplan_mistake=often"])
