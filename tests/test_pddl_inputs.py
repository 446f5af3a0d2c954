"""PDDL written by others through ``grail-analyze`` and the validator (issue 17), with real Fast Downward.

Every file is made here: binary and Latin-1 files, upper case, quantified and disjunctive goals,
derived predicates, undeclared predicates and objects, wrong arity, numeric fluents, a trivial
task, ``:goal`` before ``:init`` and requirements used without being declared.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from conftest import REPO, run_main
import warm_python
from grail.errors import PlanningError
from grail.pddl.fast_downward import FastDownward
from grail.tools.compose import fast_downward
from grail.pddl.parse import declare_requirements, parse_problem_text, undeclared_requirements
from grail.pddl.validate import parse_domain_text, validate_plan

GRIPPER = """(define (domain gripper-strips)
  (:requirements :strips)
  (:predicates (room ?r) (ball ?b) (gripper ?g) (at-robby ?r) (at ?b ?r) (free ?g) (carry ?o ?g))
  (:action move :parameters (?from ?to)
    :precondition (and (room ?from) (room ?to) (at-robby ?from))
    :effect (and (at-robby ?to) (not (at-robby ?from))))
  (:action pick :parameters (?obj ?room ?gripper)
    :precondition (and (ball ?obj) (room ?room) (gripper ?gripper) (at ?obj ?room) (at-robby ?room) (free ?gripper))
    :effect (and (carry ?obj ?gripper) (not (at ?obj ?room)) (not (free ?gripper))))
  (:action drop :parameters (?obj ?room ?gripper)
    :precondition (and (ball ?obj) (room ?room) (gripper ?gripper) (carry ?obj ?gripper) (at-robby ?room))
    :effect (and (at ?obj ?room) (free ?gripper) (not (carry ?obj ?gripper)))))
"""
GRIPPER_PROBLEM = """(define (problem g1) (:domain gripper-strips)
  (:objects rooma roomb ball1 left)
  (:init (room rooma) (room roomb) (ball ball1) (gripper left) (at-robby rooma) (free left) (at ball1 rooma))
  (:goal (and (at ball1 roomb))))
"""
ROOMS = """(define (domain rooms)
  (:requirements :strips :typing{extra})
  (:types room ball)
  (:predicates (at-robby ?r - room) (at ?b - ball ?r - room) (carry ?b - ball) (free))
  (:action move :parameters (?from ?to - room)
    :precondition (and (at-robby ?from){move_extra})
    :effect (and (at-robby ?to) (not (at-robby ?from))))
  (:action pick :parameters (?b - ball ?r - room)
    :precondition (and (at ?b ?r) (at-robby ?r) (free))
    :effect (and (carry ?b) (not (at ?b ?r)) (not (free))))
  (:action drop :parameters (?b - ball ?r - room)
    :precondition (and (carry ?b) (at-robby ?r))
    :effect (and (at ?b ?r) (free) (not (carry ?b)))))
"""
QUANTIFIED = ROOMS.format(extra=" :universal-preconditions :existential-preconditions :disjunctive-preconditions",
                          move_extra="")
ROOMS_GOALS = {
    "forall": "(forall (?x - ball) (at ?x b))",
    "exists": "(exists (?x - ball) (at ?x b))",
    "or": "(or (at b1 b) (at b2 b))",
}
TOWERS = """(define (domain towers)
  (:requirements :strips :derived-predicates :existential-preconditions)
  (:predicates (on ?x ?y) (ontable ?x) (clear ?x) (holding ?x) (handempty) (above ?x ?y))
  (:derived (above ?x ?y) (on ?x ?y))
  (:derived (above ?x ?y) (exists (?z) (and (on ?x ?z) (above ?z ?y))))
  (:action pickup :parameters (?x)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (holding ?x) (not (ontable ?x)) (not (clear ?x)) (not (handempty))))
  (:action stack :parameters (?x ?y)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (on ?x ?y) (clear ?x) (handempty) (not (holding ?x)) (not (clear ?y)))))
"""
TOWERS_PROBLEM = """(define (problem t1) (:domain towers)
  (:objects a b c)
  (:init (ontable a) (ontable b) (ontable c) (clear a) (clear b) (clear c) (handempty))
  (:goal (and (above a c) (above c b))))
"""
NUMERIC = """(define (domain counter)
  (:requirements :strips :numeric-fluents)
  (:predicates (done))
  (:functions (level))
  (:action bump :parameters () :precondition (< (level) 3) :effect (increase (level) 1))
  (:action finish :parameters () :precondition (>= (level) 3) :effect (done)))
"""


def rooms_problem(name: str, goal: str) -> str:
    return (f"(define (problem {name}) (:domain rooms)\n  (:objects a b - room b1 b2 - ball)\n"
            f"  (:init (at-robby a) (free) (at b1 a) (at b2 a))\n  (:goal {goal}))\n")


def write_case(folder: Path, domain: str | bytes, problems: dict[str, str | bytes]) -> Path:
    """A domain file and a folder of problems, as a user hands them to grail-analyze."""
    folder.mkdir(parents=True)
    domain_file = folder / "domain.pddl"
    (domain_file.write_bytes if isinstance(domain, bytes) else domain_file.write_text)(domain)
    (folder / "problems").mkdir()
    for name, text in problems.items():
        path = folder / "problems" / f"{name}.pddl"
        (path.write_bytes if isinstance(text, bytes) else path.write_text)(text)
    return domain_file


def analyze_argv(domain_file: Path, *args: str) -> list[str]:
    """``grail-analyze``'s arguments for a case written by :func:`write_case` (output in its ``out``)."""
    return [str(domain_file), str(domain_file.parent / "problems"), "-o", str(domain_file.parent / "out"),
            "tracking.enabled=false", "progress=false", f"paths.outputs={domain_file.parent / 'outputs'}", *args]


def analyze_command(domain_file: Path, *args: str) -> subprocess.CompletedProcess:
    """``python -m grail.commands.analyze`` as a user runs it: the exit code and the lines a terminal shows."""
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True", "MPLBACKEND": "Agg"}
    return warm_python.run([sys.executable, "-m", "grail.commands.analyze", *analyze_argv(domain_file, *args)],
                          cwd=REPO, env=env, timeout=300)


def analyze(domain_file: Path, *args: str) -> subprocess.CompletedProcess:
    """The same ``grail.commands.analyze.main`` the command runs, in this process (conftest.run_main)."""
    from grail.commands.analyze import main

    return run_main(main, analyze_argv(domain_file, *args))


def error_lines(run: subprocess.CompletedProcess) -> list[str]:
    return [line for line in run.stderr.splitlines() if line.startswith("grail-analyze: error:")]


# -- malformed input: one line naming the cause, exit 2, no traceback -------------------------------

BINARY = bytes(range(256)) * 4  # has a NUL byte
LATIN1_IN_CODE = GRIPPER_PROBLEM.replace("ball1", "b\xe4ll1").encode("latin-1")

MALFORMED = {
    # case: (domain, problems, extra args, what the error line must say)
    "binary problem": (GRIPPER, {"p1": BINARY}, (), "p1.pddl: a binary file, not PDDL text (NUL byte at offset 0)"),
    "binary domain": (BINARY, {"p1": GRIPPER_PROBLEM}, (), "domain.pddl: a binary file, not PDDL text"),
    "latin-1 outside a comment": (GRIPPER, {"p1": LATIN1_IN_CODE}, (),
                                  f"p1.pddl: byte 0xe4 at offset {LATIN1_IN_CODE.index(0xE4)} (line 2) is not UTF-8 "
                                  "text; save the file as UTF-8"),
    "wrong arity": (GRIPPER, {"p1": GRIPPER_PROBLEM.replace("(at-robby rooma)", "(at-robby rooma roomb)")}, (),
                    "Predicate 'at-robby' of arity 1 used with 2 arguments. Got: (at-robby rooma roomb)"),
    "undeclared predicate": (GRIPPER, {"p1": GRIPPER_PROBLEM.replace("(free left)", "(free left) (shiny ball1)")},
                             (), "problem p1: Undefined predicate. Got: shiny"),
    "undeclared object": (GRIPPER, {"p1": GRIPPER_PROBLEM.replace("(at ball1 roomb)", "(at ball2 roomb)")}, (),
                          "problem p1: Undefined object. Got: ball2"),
    "numeric fluents": (NUMERIC, {"p1": "(define (problem c1) (:domain counter) (:init (= (level) 0)) (:goal (done)))"},
                        (), "Invalid requirement. Got: :numeric-fluents"),
    "goal before init": (GRIPPER, {"p1": GRIPPER_PROBLEM.replace("(:init", "(:goal (at ball1 roomb))\n  (:init", 1)
                                   .replace("  (:goal (and (at ball1 roomb))))", ")")}, (),
                         "its (:goal ...) comes before its (:init ...); PDDL requires :objects, :init, :goal in this "
                         "order, and Fast Downward refuses this order too"),
    "undeclared requirement under --strict": (
        ROOMS.format(extra="", move_extra=" (not (= ?from ?to))"), {"p1": rooms_problem("p1", "(at b1 b)")},
        ("--strict",), "the domain uses = without declaring :equality in its (:requirements ...)"),
}


# Cases run as the command itself (a fresh interpreter: exit code and stderr as a terminal shows
# them); the others through the same main() in this process.
THROUGH_THE_COMMAND = ("binary problem", "undeclared requirement under --strict")


@pytest.mark.parametrize("case", list(MALFORMED))
def test_malformed_input_stops_with_one_line_naming_the_cause(tmp_path: Path, case: str) -> None:
    domain, problems, extra, message = MALFORMED[case]
    run = (analyze_command if case in THROUGH_THE_COMMAND else analyze)(write_case(tmp_path / "case", domain, problems),
                                                                        *extra)
    assert run.returncode == 2, run.stderr[-2000:]
    assert "Traceback" not in run.stderr
    lines = error_lines(run)
    assert len(lines) == 1, run.stderr
    assert message in lines[0]


def test_fast_downward_failures_keep_the_planners_reason_in_the_notes_written_before_stopping(tmp_path: Path) -> None:
    problems = {"p1": GRIPPER_PROBLEM.replace("(at-robby rooma)", "(at-robby rooma roomb)"),
                "p2": GRIPPER_PROBLEM.replace("(at ball1 roomb)", "(at ball2 roomb)")}
    domain_file = write_case(tmp_path / "case", GRIPPER, problems)
    run = analyze_command(domain_file)
    assert run.returncode == 2 and "Traceback" not in run.stderr
    (line,) = error_lines(run)
    assert "no task is solved with the full domain (2 error of 2)" in line
    assert "and 1 more note(s)" in line and str(domain_file.parent / "out" / "analysis" / "notes.txt") in line
    notes = (domain_file.parent / "out" / "analysis" / "notes.txt").read_text()
    assert "problem p1 left out: not solved with the full domain (error: Predicate 'at-robby' of arity 1" in notes
    assert "problem p2 left out: not solved with the full domain (error: Undefined object. Got: ball2)" in notes
    assert (domain_file.parent / "out" / "config.yaml").is_file()


# -- PDDL that Fast Downward reads: so does GRAIL --------------------------------------------------


def test_a_latin1_byte_in_a_comment_does_not_stop_the_run(tmp_path: Path) -> None:
    problem = b"; caf\xe9, written in Latin-1\n" + GRIPPER_PROBLEM.encode()
    run = analyze_command(write_case(tmp_path / "case", GRIPPER, {"p1": problem}))
    assert run.returncode == 0, run.stderr[-2000:]
    assert "GRAIL analysis: 3 rule(s), 1 task(s)" in run.stdout


def test_upper_case_pddl_is_read(tmp_path: Path) -> None:
    domain_file = write_case(tmp_path / "case", GRIPPER.upper(), {"p1": GRIPPER_PROBLEM.upper()})
    run = analyze(domain_file)
    assert run.returncode == 0, run.stderr[-2000:]
    ranking = pd.read_csv(domain_file.parent / "out" / "analysis" / "fig10b_ranking.csv")
    assert sorted(ranking["rule"]) == ["drop", "move", "pick"]
    assert ranking.set_index("rule").loc["move", "frequency"] == 1.0


def test_quantified_and_disjunctive_goals_are_read(tmp_path: Path) -> None:
    problems = {f"goal-{name}": rooms_problem(f"goal-{name}", goal) for name, goal in ROOMS_GOALS.items()}
    domain_file = write_case(tmp_path / "case", QUANTIFIED, problems)
    run = analyze(domain_file)
    assert run.returncode == 0, run.stderr[-2000:]
    tasks = pd.read_csv(domain_file.parent / "out" / "analysis" / "before_after_tasks.csv")
    assert sorted(tasks["task"]) == ["goal-exists", "goal-forall", "goal-or"]
    assert "left out" not in (domain_file.parent / "out" / "analysis" / "notes.txt").read_text()


def test_derived_predicates_are_read_and_their_plans_validated(tmp_path: Path) -> None:
    domain_file = write_case(tmp_path / "case", TOWERS, {"t1": TOWERS_PROBLEM})
    run = analyze(domain_file, "analysis.ablate=all")
    assert run.returncode == 0, run.stderr[-2000:]
    ranking = pd.read_csv(domain_file.parent / "out" / "analysis" / "fig10b_ranking.csv").set_index("rule")
    assert ranking.loc["stack", "tasks_failed_without"] == 1  # without stack nothing is ever above anything


def test_undeclared_requirements_are_read_with_a_warning_naming_them(tmp_path: Path) -> None:
    domain = ROOMS.format(extra="", move_extra=" (not (= ?from ?to)) (forall (?o - ball) (not (at ?o ?to)))")
    domain_file = write_case(tmp_path / "case", domain.replace(":typing", ""), {"p1": rooms_problem("p1", "(at b1 b)")})
    run = analyze(domain_file)
    assert run.returncode == 0, run.stderr[-2000:]
    (warning,) = [line for line in run.stderr.splitlines() if line.startswith("grail-analyze: warning:")]
    assert ":equality (for =)" in warning and ":universal-preconditions (for forall)" in warning
    assert ":typing (for types)" in warning and "--strict refuses it" in warning
    assert warning.removeprefix("grail-analyze: warning: ") in (domain_file.parent / "out" / "analysis" /
                                                                 "notes.txt").read_text()


def test_a_trivial_task_gives_no_nan_sensitivity(tmp_path: Path) -> None:
    problem = GRIPPER_PROBLEM.replace("(at ball1 roomb)", "(at ball1 rooma)")  # the goal holds already
    domain_file = write_case(tmp_path / "case", GRIPPER, {"p1": problem})
    run = analyze(domain_file, "analysis.ablate=all")
    assert run.returncode == 0, run.stderr[-2000:]
    ranking = pd.read_csv(domain_file.parent / "out" / "analysis" / "fig10b_ranking.csv")
    assert ranking["sensitivity"].tolist() == [0.0, 0.0, 0.0]
    assert ranking["importance"].notna().all()


# -- the validator and the parser on their own ----------------------------------------------------


@pytest.fixture(scope="module")
def planner() -> FastDownward:
    return fast_downward(time_limit_s=20, workers=1)


@pytest.mark.parametrize("goal", list(ROOMS_GOALS))
def test_the_validator_judges_quantified_goals_like_fast_downward(planner: FastDownward, goal: str) -> None:
    problem = rooms_problem(f"goal-{goal}", ROOMS_GOALS[goal])
    result = planner.solve(QUANTIFIED, problem)
    assert result.solved
    assert validate_plan(QUANTIFIED, problem, result.plan).valid
    short = validate_plan(QUANTIFIED, problem, result.plan[:-1])
    assert not short.valid and short.unmet_goals == (ROOMS_GOALS[goal],)


def test_the_validator_evaluates_recursive_derived_predicates(planner: FastDownward) -> None:
    result = planner.solve(TOWERS, TOWERS_PROBLEM)
    assert result.solved and len(result.plan) == 4
    assert validate_plan(TOWERS, TOWERS_PROBLEM, result.plan).valid
    # (above a c) via (on a c); (above c b) needs the recursion step only when a tower is higher
    three_high = TOWERS_PROBLEM.replace("(and (above a c) (above c b))", "(above a b)")
    plan = ["(pickup c)", "(stack c b)", "(pickup a)", "(stack a c)"]
    check = validate_plan(TOWERS, three_high, plan)
    assert check.valid  # (above a b) holds only through (on a c) and (above c b)
    assert not validate_plan(TOWERS, three_high, plan[:2]).valid


def test_derived_predicates_that_depend_on_their_own_negation_are_refused() -> None:
    domain = TOWERS.replace("(:derived (above ?x ?y) (on ?x ?y))", "(:derived (above ?x ?y) (not (above ?y ?x)))")
    with pytest.raises(PlanningError, match="not stratified"):
        validate_plan(domain, TOWERS_PROBLEM, [])


def test_what_a_domain_uses_without_declaring_is_named_and_can_be_declared() -> None:
    domain = ROOMS.format(extra="", move_extra=" (not (= ?from ?to))").replace(":typing", "")
    missing = undeclared_requirements(domain)
    assert missing == [":equality", ":typing"]
    assert undeclared_requirements(declare_requirements(domain, missing)) == []
    assert {str(r) for r in parse_domain_text(declare_requirements(domain, missing)).requirements} >= set(missing)
    problem = rooms_problem("p", "(forall (?x - ball) (at ?x b))")
    assert undeclared_requirements(problem, "problem", [":strips", ":typing"]) == [":universal-preconditions"]
    assert parse_problem_text(problem, [":universal-preconditions"]).goal is not None


def test_plan_result_reason_is_the_planners_first_meaningful_line(planner: FastDownward) -> None:
    result = planner.solve(GRIPPER, GRIPPER_PROBLEM.replace("(free left)", "(free left) (shiny ball1)"))
    assert result.status == "error"
    assert result.error_text.startswith("Fast Downward translator failed with exit code 31")
    assert result.reason == "Undefined predicate. Got: shiny"
    bad_search = fast_downward(search="nosuch()", workers=1).solve(GRIPPER, GRIPPER_PROBLEM)
    assert bad_search.reason == "Plugin 'nosuch' is not defined."
    assert planner.solve(GRIPPER, GRIPPER_PROBLEM).reason == ""
