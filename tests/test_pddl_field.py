"""PDDL the field writes, read as Fast Downward reads it (issue 37), on IPC tasks GRAIL did not write.

Ten IPC families take action costs from functions (``(increase (total-cost) (road-length ?l1 ?l2))``)
and five write types the ``pddl`` library refuses (``- object`` with no ``object`` declared, a type
with two parents, a type named ``object``): tests/data/ipc_field/SOURCE.md. Each is read without
a requirement warning, planned by Fast Downward through GRAIL, and its plan replayed by GRAIL's
validator with the cost Fast Downward printed. What Fast Downward refuses is refused in one line
with its own words, which each case gets from Fast Downward itself.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from conftest import REPO, run_main

from grail.errors import PlanningError
from grail.pddl.fast_downward import FastDownward
from grail.pddl.parse import (
    parse_domain_text,
    parse_problem_text,
    read_pddl_file,
    undeclared_requirements,
)
from grail.pddl.validate import plan_steps, validate_plan
from grail.tools.compose import fast_downward

FIELD = REPO / "tests" / "data" / "ipc_field"
COST_FUNCTIONS = ("agricola-opt18-strips", "cavediving-14-adl", "data-network-opt18-strips", "elevators-opt08-strips",
                  "folding-opt23-adl", "labyrinth-opt23-adl", "recharging-robots-opt23-adl",
                  "ricochet-robots-opt23-adl", "transport-opt08-strips", "woodworking-opt08-strips")
TYPES = ("assembly", "caldera-split-opt18-adl", "organic-synthesis-split-opt18-strips", "storage",
         "tidybot-opt11-strips")
FAMILIES = COST_FUNCTIONS + TYPES
# Tasks Fast Downward takes more than ~10 s on: its plan is kept beside the task (SOURCE.md).
STORED = tuple(family for family in FAMILIES if any((FIELD / family).glob("*.fd-plan")))
# A search that solves each task in seconds (greedy best-first with FF; blind A* where FF is slow).
SEARCH = {"data-network-opt18-strips": "astar(blind())"}


def task(family: str) -> tuple[str, str, Path]:
    """The family's domain text, its problem's text and the problem file."""
    (problem,) = (path for path in (FIELD / family).glob("*.pddl") if path.name != "domain.pddl")
    return read_pddl_file(FIELD / family / "domain.pddl"), read_pddl_file(problem), problem


def planner(family: str) -> FastDownward:
    return fast_downward(search=SEARCH.get(family, "lazy_greedy([ff()])"), time_limit_s=60, workers=1)


def test_the_families_are_the_fifteen_the_issue_names() -> None:
    assert sorted(path.name for path in FIELD.iterdir() if path.is_dir()) == sorted(FAMILIES)
    assert set(STORED) == {"agricola-opt18-strips", "cavediving-14-adl", "organic-synthesis-split-opt18-strips",
                           "ricochet-robots-opt23-adl"}


@pytest.mark.parametrize("family", FAMILIES)
def test_the_task_is_read_with_no_requirement_added(family: str) -> None:
    """Before: ``:numeric-fluents`` was added with a warning (and Fast Downward refused the added
    requirement), ``:typing`` was asked of ``:adl`` domains, and the type families did not parse."""
    domain, problem, _ = task(family)
    assert undeclared_requirements(domain) == []
    parsed = parse_domain_text(domain)
    declared = [str(requirement) for requirement in parsed.requirements]
    assert undeclared_requirements(problem, "problem", declared) == []
    assert parse_problem_text(problem, declared).domain_name == parsed.name


@pytest.mark.parametrize("family", [family for family in FAMILIES if family not in STORED])
def test_fast_downward_plans_it_and_grails_validator_finds_the_cost_fast_downward_printed(family: str) -> None:
    domain, problem, _ = task(family)
    result = planner(family).solve(domain, problem)
    assert result.solved, result.reason
    check = validate_plan(domain, problem, result.plan)
    assert check.valid, check.first_failure or check.unmet_goals
    assert check.cost == result.cost
    broken = validate_plan(domain, problem, result.plan[1:])  # the validator can say no: the first step left out
    assert not broken.valid


@pytest.mark.parametrize("family", STORED)
def test_the_plan_fast_downward_made_is_valid_with_the_cost_it_printed(family: str) -> None:
    domain, problem, path = task(family)
    plan_text = path.with_suffix(".fd-plan").read_text()
    printed = int(re.search(r"^; cost = (\d+)", plan_text, re.MULTILINE).group(1))
    check = validate_plan(domain, problem, plan_text.splitlines())
    assert check.valid, check.first_failure or check.unmet_goals
    assert check.cost == printed
    assert not validate_plan(domain, problem, plan_steps(plan_text.splitlines())[1:]).valid


def test_a_cost_is_the_value_the_problem_gives_the_function() -> None:
    """transport: each drive costs the road-length of its road; a longer road costs the plan more."""
    domain, problem, _ = task("transport-opt08-strips")
    result = planner("transport-opt08-strips").solve(domain, problem)
    assert result.solved, result.reason
    drives = [step.split() for step in result.plan if step.startswith("(drive ")]
    assert drives
    _, _, start, end = drives[0]
    road = f"(road-length {start} {end.rstrip(')')})"
    length = int(re.search(re.escape(f"(= {road} ") + r"(\d+)\)", problem).group(1))
    longer = problem.replace(f"(= {road} {length})", f"(= {road} {length + 1000})")
    uses = sum(1 for _, _, a, b in drives if (a, b.rstrip(")")) == (start, end.rstrip(")")))
    assert validate_plan(domain, longer, result.plan).cost == result.cost + 1000 * uses
    no_metric = problem.replace("(:metric minimize (total-cost))", "")
    assert validate_plan(domain, no_metric, result.plan).cost == len(result.plan)  # Fast Downward counts steps then


TWO_PARENTS = """(define (domain amphibious)
  (:requirements :strips :typing)
  (:types car boat - vehicle  amphibian - car  amphibian - boat  place)
  (:predicates (at ?v - vehicle ?p - place) (road ?a ?b - place) (water ?a ?b - place))
  (:action drive :parameters (?v - car ?a ?b - place)
    :precondition (and (at ?v ?a) (road ?a ?b)) :effect (and (at ?v ?b) (not (at ?v ?a))))
  (:action sail :parameters (?v - boat ?a ?b - place)
    :precondition (and (at ?v ?a) (water ?a ?b)) :effect (and (at ?v ?b) (not (at ?v ?a)))))
"""
TWO_PARENTS_PROBLEM = """(define (problem cross) (:domain amphibious)
  (:objects duck - amphibian town shore island - place)
  (:init (at duck town) (road town shore) (water shore island))
  (:goal (at duck island)))
"""


def test_a_type_with_two_parents_is_both() -> None:
    """Fast Downward reads ``amphibian - car`` and ``amphibian - boat`` as both; so does the validator."""
    result = fast_downward(workers=1).solve(TWO_PARENTS, TWO_PARENTS_PROBLEM)
    assert result.solved and result.plan == ("(drive duck town shore)", "(sail duck shore island)")
    check = validate_plan(TWO_PARENTS, TWO_PARENTS_PROBLEM, result.plan)
    assert check.valid and check.cost == result.cost == 2
    one_parent = TWO_PARENTS.replace("  amphibian - boat", "")
    refused = validate_plan(one_parent, TWO_PARENTS_PROBLEM, result.plan)
    assert not refused.valid and "object duck is not of type boat" in refused.first_failure
    assert not fast_downward(workers=1).solve(one_parent, TWO_PARENTS_PROBLEM).solved


# -- numbers Fast Downward refuses: refused with its words -----------------------------------------

FUEL = """(define (domain fuel)
  (:requirements :strips :action-costs)
  (:predicates (at ?x) (road ?x ?y))
  (:functions (fuel) (dist ?x ?y) (total-cost))
  (:action go :parameters (?x ?y)
   :precondition (and (at ?x) (road ?x ?y){condition})
   :effect (and (not (at ?x)) (at ?y) {effect})))
"""
FUEL_PROBLEM = """(define (problem trip) (:domain fuel) (:objects a b)
  (:init (at a) (road a b) (= (fuel) 3) (= (dist a b) 4) (= (total-cost) 0))
  (:goal (at b)) (:metric minimize (total-cost)))
"""
REFUSED = {
    "a comparison in a precondition": (" (>= (fuel) 1)", "(increase (total-cost) 1)"),
    "decrease": ("", "(decrease (fuel) 1)"),
    "assign": ("", "(assign (fuel) 1)"),
    "an increase of another function": ("", "(increase (fuel) 1)"),
    "a fractional cost": ("", "(increase (total-cost) 1.5)"),
}


def test_a_cost_from_a_function_plans_with_that_cost() -> None:
    domain = FUEL.format(condition="", effect="(increase (total-cost) (dist ?x ?y))")
    result = fast_downward(workers=1).solve(domain, FUEL_PROBLEM)
    assert result.solved and result.cost == 4
    assert validate_plan(domain, FUEL_PROBLEM, result.plan).cost == 4


@pytest.mark.parametrize("case", list(REFUSED))
def test_numbers_fast_downward_refuses_are_refused_in_one_line_with_its_words(case: str) -> None:
    condition, effect = REFUSED[case]
    domain = FUEL.format(condition=condition, effect=effect)
    theirs = fast_downward(workers=1, grounder="fast_downward").solve(domain, FUEL_PROBLEM)
    assert theirs.status == "error" and theirs.reason
    with pytest.raises(PlanningError) as refused:
        parse_domain_text(domain)
    line = str(refused.value)
    assert "\n" not in line and line.startswith("PDDL domain does not parse: action go: ")
    assert theirs.reason in line, (theirs.reason, line)


def test_a_numeric_fluent_declared_nowhere_is_refused_not_given_a_requirement() -> None:
    """GRAIL used to add ``:numeric-fluents`` with a warning, and Fast Downward then refused the
    requirement GRAIL had added; now the line is Fast Downward's refusal of the domain as written."""
    domain = FUEL.replace(" :action-costs", "").replace(" (total-cost))", ")").format(condition="",
                                                                                      effect="(decrease (fuel) 1)")
    problem = FUEL_PROBLEM.replace(" (= (total-cost) 0)", "").replace(" (:metric minimize (total-cost))", "")
    theirs = fast_downward(workers=1, grounder="fast_downward").solve(domain, problem)
    assert theirs.status == "error" and theirs.reason == "Undefined predicate. Got: decrease"
    assert undeclared_requirements(domain) == []
    with pytest.raises(PlanningError, match=re.escape(theirs.reason)):
        parse_domain_text(domain)


PROBLEM_REFUSED = {
    "a maximized metric": ("(:metric minimize (total-cost))", "(:metric maximize (total-cost))"),
    "a fractional function value": ("(= (dist a b) 4)", "(= (dist a b) 4.5)"),
}


@pytest.mark.parametrize("case", list(PROBLEM_REFUSED))
def test_a_problem_fast_downward_refuses_is_refused_by_the_validator_with_its_words(case: str) -> None:
    domain = FUEL.format(condition="", effect="(increase (total-cost) (dist ?x ?y))")
    problem = FUEL_PROBLEM.replace(*PROBLEM_REFUSED[case])
    theirs = fast_downward(workers=1, grounder="fast_downward").solve(domain, problem)
    assert theirs.status == "error" and theirs.reason
    with pytest.raises(PlanningError) as refused:
        validate_plan(domain, problem, ["(go a b)"])
    assert "\n" not in str(refused.value) and theirs.reason in str(refused.value)


@pytest.mark.parametrize("metric", ["(:metric minimize (total-cost))", ""])
def test_a_step_whose_cost_the_problem_does_not_set_is_not_applied(metric: str) -> None:
    """Fast Downward applies no step whose cost function has no value, metric or not: the task has no plan."""
    domain = FUEL.format(condition="", effect="(increase (total-cost) (dist ?x ?y))")
    problem = FUEL_PROBLEM.replace("(= (dist a b) 4)", "").replace("(:metric minimize (total-cost))", metric)
    assert fast_downward(workers=1, grounder="fast_downward").solve(domain, problem).status == "unsolvable"
    check = validate_plan(domain, problem, ["(go a b)"])
    assert not check.valid and check.steps_applied == 0
    assert check.first_failure == ("step 1 (go a b): its cost (dist a b) is not set in the problem's (:init ...) "
                                   "(Fast Downward applies no such step)")


def test_arithmetic_in_a_cost_is_refused_where_fast_downward_stops_on_it() -> None:
    domain = FUEL.format(condition="", effect="(increase (total-cost) (+ (dist ?x ?y) 1))")
    theirs = fast_downward(workers=1, grounder="fast_downward").solve(domain, FUEL_PROBLEM)
    assert theirs.status == "error" and "TRANSLATE_CRITICAL_ERROR" in theirs.error_text
    with pytest.raises(PlanningError, match=r"action go: an action cost is a number or a function term, not "
                                            r"arithmetic .* Got: \(\+ \(dist \?x \?y\) 1\)"):
        parse_domain_text(domain)


# -- through grail-analyze, the command that takes PDDL written by others -----------------------------


def analyze(domain: Path, problems: Path, out: Path):  # type: ignore[no-untyped-def]
    from grail.commands.analyze import main

    return run_main(main, [str(domain), str(problems), "-o", str(out), "tracking.enabled=false", "progress=false",
                           f"paths.outputs={out / 'outputs'}"])


@pytest.mark.parametrize("family", ["transport-opt08-strips", "storage"])
def test_grail_analyze_runs_on_the_field_task_without_a_warning(tmp_path: Path, family: str) -> None:
    run = analyze(FIELD / family / "domain.pddl", FIELD / family, tmp_path / "out")
    assert run.returncode == 0, run.stderr[-2000:]
    assert "warning" not in run.stderr
    assert "GRAIL analysis: " in run.stdout and "1 task(s)" in run.stdout
    assert "plans valid (validator)" in run.stdout


def test_grail_analyze_refuses_a_numeric_precondition_in_one_line(tmp_path: Path) -> None:
    (tmp_path / "problems").mkdir()
    (tmp_path / "domain.pddl").write_text(FUEL.format(condition=" (>= (fuel) 1)", effect="(increase (total-cost) 1)"))
    (tmp_path / "problems" / "trip.pddl").write_text(FUEL_PROBLEM)
    run = analyze(tmp_path / "domain.pddl", tmp_path / "problems", tmp_path / "out")
    assert run.returncode == 2
    lines = [line for line in run.stderr.splitlines() if line.startswith("grail-analyze: error:")]
    assert lines == [line for line in run.stderr.splitlines() if line.strip()], run.stderr
    assert "Expected logical operator or predicate name. Got: >=" in lines[0]
