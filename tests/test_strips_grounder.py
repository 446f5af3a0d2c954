"""GRAIL's STRIPS grounder (planner.grounder=grail) against Fast Downward's translator (fast_downward).

What a user checks: the same plans on GRAIL's mazes, the same optimal costs and verdicts on
domains written by others and on random tasks (every plan replayed by the independent
validator), and the translator itself for what the grounder does not cover.
"""

from __future__ import annotations

import itertools
import random
from collections.abc import Iterable
from pathlib import Path

import pytest

from grail.errors import ConfigError
from grail.pddl import fd_components
from grail.pddl.fast_downward import _bin_folder
from grail.pddl.validate import declared_constants, successors, validate_plan
from grail.tasks.maze import generate_mazes, to_problem_pddl
from grail.tools.compose import fast_downward

DATA = Path(__file__).parent / "data"
GRAIL = fast_downward(grounder="grail")
TRANSLATOR = fast_downward(grounder="fast_downward")
BY_THE_TRANSLATOR = "Instantiating..."  # printed by Fast Downward's instantiation only


def _translation_log(tmp_path: Path, domain: str, problem: str, grounder: str = "grail", bound: int = 100_000) -> str:
    """What the translator worker printed for one task (which grounder ran is in it)."""
    (tmp_path / "domain.pddl").write_text(domain)
    (tmp_path / "problem.pddl").write_text(problem)
    pool = fd_components.translator_pool(_bin_folder(), 2048)
    outcome, _ = pool.translate(tmp_path / "domain.pddl", tmp_path / "problem.pddl", tmp_path / "output.sas",
                                20, 60, grounder, bound)
    assert outcome is not None
    return outcome.stdout


def _mazes(domain: str, n: int, rows: int = 8) -> list[str]:
    typed, constants = "(:types" in domain, declared_constants(domain)
    mazes = generate_mazes(n=n, rows=rows, cols=rows, seed=3, min_distance=rows)
    return [to_problem_pddl(m, "simple_maze", f"maze{i:02d}", typed, constants) for i, m in enumerate(mazes)]


def test_on_mazes_the_grounder_finds_the_plans_the_translator_finds(tmp_path: Path) -> None:
    domain = (DATA / "maze_domain.pddl").read_text()
    problems = _mazes(domain, 30)
    ours, theirs = GRAIL.solve_many(domain, problems, progress=False), TRANSLATOR.solve_many(domain, problems,
                                                                                            progress=False)
    assert all(result.solved for result in theirs)
    assert [r.plan for r in ours] == [r.plan for r in theirs]
    assert [r.ground_actions for r in ours] == [r.ground_actions for r in theirs]  # the same operators
    log = _translation_log(tmp_path, domain, problems[0])
    assert "Grounding with GRAIL's STRIPS grounder" in log and BY_THE_TRANSLATOR not in log, log


@pytest.mark.parametrize("family", ["blocks", "gripper"])
def test_on_domains_written_by_others_costs_and_verdicts_are_the_translators(tmp_path: Path, family: str) -> None:
    domain = (DATA / family / "domain.pddl").read_text()
    for path in sorted((DATA / family).glob("p*.pddl")):
        problem = path.read_text()
        ours, theirs = GRAIL.solve(domain, problem), TRANSLATOR.solve(domain, problem)
        assert (ours.status, ours.cost) == (theirs.status, theirs.cost), path.name
        assert ours.solved and validate_plan(domain, problem, ours.plan).valid, path.name
        assert BY_THE_TRANSLATOR not in _translation_log(tmp_path, domain, problem), path.name


# An atom both deleted and (under a condition) added by one step stays true when the condition
# holds (PDDL: deletions first, then additions); here the goal needs exactly that.
ADD_AFTER_DELETE = """(define (domain flip) (:requirements :strips :conditional-effects :negative-preconditions)
  (:predicates (p) (q) (r) (s))
  (:action a :parameters () :precondition (not (r))
    :effect (and (r) (not (p)) (when (and (q) (not (s))) (p)))))"""


@pytest.mark.parametrize("init, solvable", [("(p) (q)", True), ("(p) (q) (s)", False), ("(p)", False)])
def test_an_atom_added_and_deleted_by_one_step_is_true(init: str, solvable: bool) -> None:
    problem = f"(define (problem f) (:domain flip) (:init {init}) (:goal (and (p) (r))))"
    ours, theirs = GRAIL.solve(ADD_AFTER_DELETE, problem), TRANSLATOR.solve(ADD_AFTER_DELETE, problem)
    assert ours.status == theirs.status == ("solved" if solvable else "unsolvable")
    if solvable:
        assert ours.plan == theirs.plan == ("(a)",)


# (w) can change (c deletes it) but never becomes true: "(not (w))" always holds, "(w)" never.
NEVER_TRUE = """(define (domain never) (:requirements :strips :conditional-effects :negative-preconditions)
  (:predicates (w) (g) (h))
  (:action c :parameters () :precondition (and) :effect (not (w)))
  (:action a :parameters () :precondition (not (w)) :effect (and (when (not (w)) (g)) (when (w) (not (h))))))"""


def test_a_fluent_that_never_becomes_true_is_false_in_every_condition() -> None:
    problem = "(define (problem n) (:domain never) (:init (h)) (:goal (and (g) (h))))"
    ours, theirs = GRAIL.solve(NEVER_TRUE, problem), TRANSLATOR.solve(NEVER_TRUE, problem)
    assert ours.plan == theirs.plan == ("(a)",)


OUTSIDE = {
    "action costs": """(define (domain c) (:requirements :strips :action-costs)
  (:predicates (p) (q)) (:functions (total-cost))
  (:action a :parameters () :precondition (p) :effect (and (q) (increase (total-cost) 3))))""",
    "a universal precondition": """(define (domain c) (:requirements :strips :universal-preconditions)
  (:predicates (p) (q))
  (:action a :parameters () :precondition (forall (?x) (p)) :effect (q)))""",
}


@pytest.mark.parametrize("feature", list(OUTSIDE))
def test_what_the_grounder_does_not_cover_goes_to_the_translator(tmp_path: Path, feature: str) -> None:
    metric = "(:metric minimize (total-cost))" if feature == "action costs" else ""
    init = "(= (total-cost) 0)" if feature == "action costs" else ""
    problem = f"(define (problem c) (:domain c) (:objects o) (:init (p) {init}) (:goal (q)) {metric})"
    ours, theirs = GRAIL.solve(OUTSIDE[feature], problem), TRANSLATOR.solve(OUTSIDE[feature], problem)
    assert ours.solved and (ours.plan, ours.cost) == (theirs.plan, theirs.cost)
    assert BY_THE_TRANSLATOR in _translation_log(tmp_path, OUTSIDE[feature], problem)


def test_a_goal_walled_off_is_the_translators_unsolvable_task(tmp_path: Path) -> None:
    domain = (DATA / "maze_domain.pddl").read_text()
    problem = _mazes(domain, 1, rows=5)[0].replace("(open cell", "(blocked cell")
    assert GRAIL.solve(domain, problem).status == TRANSLATOR.solve(domain, problem).status == "unsolvable"
    assert "No relaxed solution" in _translation_log(tmp_path, domain, problem)


def _random_task(rng: random.Random) -> tuple[str, str]:
    """A small typed STRIPS task with negative preconditions, equality, constants, conditional and
    forall effects (the fragment the grounder covers), drawn at random; its goal is, as often as
    not, what a random walk of the validator's successors reached (solvable), else drawn blindly."""
    predicates = {"p0": 0, "p1": 1, "p2": 1, "p3": 2, "p4": 2, "s1": 1, "s2": 2}  # s*: never changed (static)
    objects = {"a": "ta", "b": "ta", "c": "tb", "d": "tb"}

    def literal(variables: list[str], fluent_only: bool = False) -> str:
        if len(variables) >= 2 and not fluent_only and rng.random() < 0.1:
            return f"(not (= {variables[0]} {variables[1]}))"
        name = rng.choice([n for n in predicates if not (fluent_only and n.startswith("s"))])
        atom = "(" + " ".join([name, *(rng.choice([*variables, "k"]) for _ in range(predicates[name]))]) + ")"
        return f"(not {atom})" if rng.random() < 0.3 else atom

    actions = []
    for i in range(rng.randint(2, 4)):
        params = [f"?x{j}" for j in range(rng.randint(0, 2))]
        typed = " ".join(f"{p} - {rng.choice(['ta', 'tb'])}" for p in params)
        pre = " ".join(literal(params) for _ in range(rng.randint(0, 2)))
        effects = [literal(params, fluent_only=True) for _ in range(rng.randint(1, 3))]
        if rng.random() < 0.5:
            effects.append(f"(when (and {literal(params)}) {literal(params, fluent_only=True)})")
        if rng.random() < 0.3:
            effects.append(f"(forall (?y - tb) (when {literal(['?y'])} {literal(['?y'], fluent_only=True)}))")
        actions.append(f"(:action act{i} :parameters ({typed}) :precondition (and {pre}) :effect (and "
                       f"{' '.join(effects)}))")
    declared = " ".join("(" + " ".join([n, *(f"?v{j}" for j in range(arity))]) + ")" for n, arity in predicates.items())
    domain = ("(define (domain rnd) (:requirements :strips :typing :negative-preconditions :equality "
              f":conditional-effects) (:types ta tb) (:constants k - tb) (:predicates {declared}) "
              + " ".join(actions) + ")")
    names = [*objects, "k"]
    ground = ["(" + " ".join([n, *args]) + ")" for n, arity in predicates.items()
              for args in itertools.product(names, repeat=arity)]
    declared_objects = " ".join(f"{o} - {t}" for o, t in objects.items())

    def problem(init: Iterable[str], goal: Iterable[str]) -> str:
        return (f"(define (problem r) (:domain rnd) (:objects {declared_objects}) (:init {' '.join(init)}) "
                f"(:goal (and {' '.join(goal)})))")

    init = frozenset(rng.sample(ground, rng.randint(2, 8)))
    state = init
    if rng.random() < 0.5:
        for _ in range(rng.randint(1, 4)):  # a random walk of applicable steps
            steps = [after for i in range(len(actions)) for _, after in successors(domain, problem(state, ["(p0)"]),
                                                                                   f"act{i}")]
            state = rng.choice(steps) if steps else state
    new = sorted(state - init) or [g for g in ground if not g.startswith("(s")]
    return domain, problem(init, rng.sample(new, min(len(new), rng.randint(1, 2))))


def test_on_random_tasks_costs_and_verdicts_are_the_translators_and_every_plan_validates() -> None:
    rng = random.Random(14)
    verdicts = []
    for _ in range(60):
        domain, problem = _random_task(rng)
        ours, theirs = GRAIL.solve(domain, problem), TRANSLATOR.solve(domain, problem)
        assert (ours.status, ours.cost) == (theirs.status, theirs.cost), (domain, problem)
        if ours.solved:
            assert validate_plan(domain, problem, ours.plan).valid, (domain, problem, ours.plan)
        verdicts.append(ours.status)
    assert verdicts.count("solved") >= 20 and verdicts.count("unsolvable") >= 5, verdicts  # the draw makes both


def test_an_unknown_grounder_is_refused_naming_the_valid_ones() -> None:
    with pytest.raises(ConfigError, match="grounder must be one of grail, fast_downward, got 'lifted'"):
        fast_downward(grounder="lifted")


def test_parameters_bound_only_by_fluents_are_handed_to_the_translator(tmp_path: Path, caplog) -> None:
    """Seven parameters over 15 objects, constrained only by a fluent: 15^7 bindings for this grounder
    (the translator's relaxed reachability finds the 9 that matter); past its bound the translator grounds it."""
    domain, problem = ((DATA / "fluent_product" / name).read_text() for name in ("domain.pddl", "p01.pddl"))
    log = _translation_log(tmp_path, domain, problem)
    assert "GRAIL's grounder gave up: action walk would take 170,859,375 bindings, over the bound of 100,000" in log
    assert BY_THE_TRANSLATOR in log
    with caplog.at_level("WARNING", logger="grail.pddl.fast_downward"):
        ours = fast_downward(grounder="grail", grounder_bound=100_000).solve(domain, problem)
    theirs = TRANSLATOR.solve(domain, problem)
    assert ours.solved and (ours.plan, ours.cost) == (theirs.plan, theirs.cost) and ours.cost == 2
    assert validate_plan(domain, problem, ours.plan).valid
    assert "handed a task to Fast Downward's translator" in caplog.text and "170,859,375" in caplog.text


def test_the_bound_is_a_setting_and_below_it_a_maze_goes_to_the_translator(tmp_path: Path) -> None:
    domain = (DATA / "maze_domain.pddl").read_text()
    problem = _mazes(domain, 1)[0]
    tight = fast_downward(grounder="grail", grounder_bound=10)
    assert tight.solve(domain, problem).plan == TRANSLATOR.solve(domain, problem).plan
    log = _translation_log(tmp_path, domain, problem, bound=10)
    assert "over the bound of 10;" in log and BY_THE_TRANSLATOR in log
    with pytest.raises(ConfigError, match="grounder_bound must be >= 1"):
        fast_downward(grounder_bound=0)


@pytest.mark.parametrize("family", sorted(path.name for path in (DATA / "ipc").iterdir() if path.is_dir()))
def test_on_ipc_tasks_costs_and_verdicts_are_the_translators(family: str) -> None:
    """Small tasks of ten IPC families (tests/data/ipc/SOURCE.md), each plan replayed by the validator."""
    domain = (DATA / "ipc" / family / "domain.pddl").read_text()
    for path in sorted((DATA / "ipc" / family).glob("p*.pddl")):
        problem = path.read_text()
        ours, theirs = GRAIL.solve(domain, problem), TRANSLATOR.solve(domain, problem)
        assert ours.solved and (ours.status, ours.cost) == (theirs.status, theirs.cost), path.name
        assert validate_plan(domain, problem, ours.plan).valid, path.name
