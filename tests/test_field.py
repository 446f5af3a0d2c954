"""The field's systems in GRAIL's framework: BFGP++ (its own binary) and macq's learners, each end to end on a small case."""

from __future__ import annotations

import random
import re
from pathlib import Path

import pandas as pd
import pytest
from conftest import run_grail

from grail.domain.reference import nominal_moves
from grail.errors import PlanningError
from grail.field.learners import LEARNERS, learn
from grail.field.traces import drives, random_walk
from grail.pddl.bfgp import BFGPPlanner, compile_domain
from grail.pddl.planner import PlannerSession
from grail.pddl.validate import declared_constants, parse_domain_text, validate_plan
from grail.symbols.grounding import MotorPrimitive
from grail.tasks.maze import Maze, fewest_steps, generate_mazes, to_problem_pddl
from grail.tools.compose import fast_downward

# A maze domain as GRAIL's LLM writes it: the turns are conditional effects on the heading (BFGP++ takes none).
DOMAIN = """(define (domain grail_maze)
  (:requirements :strips :typing :negative-preconditions :conditional-effects)
  (:types cell direction)
  (:constants up right down left - direction)
  (:predicates (at ?c - cell) (open ?c - cell) (blocked ?c - cell) (adjacent ?from - cell ?to - cell ?dir - direction)
               (facing ?dir - direction))
  (:action move_forward
    :parameters (?from - cell ?to - cell ?dir - direction)
    :precondition (and (at ?from) (facing ?dir) (adjacent ?from ?to ?dir) (open ?to))
    :effect (and (not (at ?from)) (at ?to)))
  (:action turn_left
    :parameters ()
    :precondition (and)
    :effect (and (when (facing up) (and (facing left) (not (facing up))))
                 (when (facing right) (and (facing up) (not (facing right))))
                 (when (facing down) (and (facing right) (not (facing down))))
                 (when (facing left) (and (facing down) (not (facing left))))))
  (:action turn_right
    :parameters ()
    :precondition (and)
    :effect (and (when (facing up) (and (facing right) (not (facing up))))
                 (when (facing right) (and (facing down) (not (facing right))))
                 (when (facing down) (and (facing left) (not (facing down))))
                 (when (facing left) (and (facing up) (not (facing left)))))))
"""
QUARTER_TURN = 0.7853981633974483  # rad/s for 2 s
PRIMITIVES = {"move_forward": MotorPrimitive({"u": 0.5}, 2.0, "translation", "one cell"),
              "turn_left": MotorPrimitive({"wz": QUARTER_TURN}, 2.0, "rotation", "a quarter turn"),
              "turn_right": MotorPrimitive({"wz": -QUARTER_TURN}, 2.0, "rotation", "a quarter turn")}
MOVES = nominal_moves(PRIMITIVES, 1.0)


def _problem(maze: Maze, name: str, domain_text: str = DOMAIN) -> str:
    return to_problem_pddl(maze, "grail_maze", name, True, declared_constants(domain_text))


def _corridor(n: int) -> Maze:
    return Maze(1, n, frozenset(), (0, 0), (0, n - 1), "right")


def test_bfgp_compiled_domain_plans_as_the_original(tmp_path: Path) -> None:
    """The domain BFGP++ is given has no conditional effect and no constant in an action, and Fast Downward
    finds plans of the same optimal length with it as with the original on a maze that needs turns."""
    compiled = compile_domain(parse_domain_text(DOMAIN))
    text = compiled.pddl()
    assert "(when" not in text and "(facing up)" not in text
    assert {a.source for a in compiled.actions} == {"move_forward", "turn_left", "turn_right"}
    maze = generate_mazes(1, 5, 5, 0.2, seed=3)[0]
    pins = " ".join(f"({pin} {constant})" for constant, pin in compiled.pins.items())
    problem = _problem(maze, "m1")
    original = fast_downward(workers=1).solve(DOMAIN, problem)
    plain = fast_downward(workers=1).solve(text, problem.replace("(:init", f"(:init {pins}", 1))
    assert original.solved and plain.solved
    assert len(plain.plan) == len(original.plan) == fewest_steps(maze, MOVES)
    steps = [compiled.original_step(step) for step in plain.plan]
    assert validate_plan(DOMAIN, problem, steps).valid  # and its steps, said in the original's terms, are valid there


def test_bfgp_synthesises_a_corridor_program_that_generalises(tmp_path: Path) -> None:
    """BFGP++'s own binary finds a program on three short corridors; it solves longer ones, checked by GRAIL's validator."""
    planner = BFGPPlanner(program_lines=6, extra_pointers=0, n_training=3, synthesis_time_limit_s=120,
                          time_limit_s=20, memory_limit_mb=1024, evaluation_functions=[])
    training = [_problem(_corridor(n), f"c{n}") for n in (3, 4, 5)]
    preparation = planner.prepare(DOMAIN, training, PlannerSession(None, tmp_path, tmp_path / "bfgp"))
    assert planner.program is not None, planner.synthesis_output[-2000:]
    assert "SOLUTION FOUND" in planner.verdict
    assert (tmp_path / "bfgp" / "program.prog").is_file() and preparation.metrics["bfgp_program_found"] == 1.0
    longer = [_problem(_corridor(n), f"e{n}") for n in (7, 12)]
    results = planner.solve_many(DOMAIN, longer)
    assert [r.status for r in results] == ["solved", "solved"]
    for text, result, n in zip(longer, results, (7, 12)):
        assert len(result.plan) == n - 1 and validate_plan(DOMAIN, text, result.plan).valid


def test_bfgp_without_a_program_reports_its_own_words(tmp_path: Path) -> None:
    """Three lines are too few for a maze: BFGP++ says so itself, and every problem fails with its words."""
    planner = BFGPPlanner(program_lines=3, extra_pointers=0, n_training=2, synthesis_time_limit_s=60,
                          time_limit_s=10, memory_limit_mb=1024, evaluation_functions=[])
    mazes = generate_mazes(2, 6, 6, 0.3, seed=5)
    planner.prepare(DOMAIN, [_problem(m, f"t{i}") for i, m in enumerate(mazes)],
                    PlannerSession(None, tmp_path, tmp_path / "bfgp"))
    assert planner.program is None
    assert planner.verdict == "[INFO] SOLUTION NOT FOUND :("
    results = planner.solve_many(DOMAIN, [_problem(mazes[0], "e1")])
    assert results[0].status == "failed" and "SOLUTION NOT FOUND" in results[0].error_text


@pytest.fixture(scope="module")
def walked() -> tuple[Maze, list]:
    maze = generate_mazes(1, 4, 4, 0.2, seed=7)[0]
    return maze, [random_walk(maze, MOVES, 300, random.Random(i)) for i in range(2)]


def test_macq_observer_learns_a_ground_domain_that_plans_where_it_walked(walked) -> None:
    """Observer, from the robot's walks, learns ground actions in the task's predicates; Fast Downward plans
    the walked maze with them, and the plan drives there (every cell open, the goal reached) as short as it can."""
    maze, traces = walked
    learned = learn("observer", traces, "grail_maze")
    domain = parse_domain_text(learned.domain_text)
    assert learned.actions == len(domain.actions) > 3 and all(not a.parameters for a in domain.actions)
    result = fast_downward(workers=1).solve(learned.domain_text, _problem(maze, "walked", learned.domain_text))
    assert result.solved, result.error_text
    assert drives(maze, MOVES, [learned.primitive(step) for step in result.plan])
    assert len(result.plan) == fewest_steps(maze, MOVES)


def test_macq_locm_learns_lifted_actions_in_predicates_of_its_own(walked) -> None:
    """LOCM learns one lifted action per primitive from the action sequence alone; its predicates are its own
    state machines', so Fast Downward refuses a maze problem in the task's predicates."""
    maze, traces = walked
    learned = learn("locm", traces, "grail_maze")
    domain = parse_domain_text(learned.domain_text)
    assert sorted(str(a.name) for a in domain.actions) == ["move_forward", "turn_left", "turn_right"]
    assert not {str(p.name) for p in domain.predicates} & {"at", "open", "adjacent", "facing"}
    result = fast_downward(workers=1).solve(learned.domain_text, _problem(maze, "walked"))
    assert result.status == "error" and "Undefined predicate" in result.reason


def test_macq_arms_learns_one_typed_action_per_primitive_or_names_what_pddl_cannot_say() -> None:
    """ARMS learns one action per primitive over the objects' types; written as PDDL, a relation is said over
    the action's parameters, and one that names a type the action has none of is refused with both named."""
    maze = generate_mazes(1, 4, 4, 0.2, seed=7)[0]
    traces = [random_walk(maze, MOVES, 50, random.Random(i)) for i in range(2)]
    learned = learn("arms", traces, "grail_maze", time_limit_s=120)
    assert learned.actions == 3, learned.note
    if learned.domain_text is None:
        assert re.search(r"macq arms learned \((move_forward|turn_left|turn_right) [a-z ]+\) with the relation "
                         r"\([a-z ]+\), which names a (cell|direction) the action has no parameter for", learned.note)
    else:
        domain = parse_domain_text(learned.domain_text)
        assert sorted(str(a.name) for a in domain.actions) == ["move_forward", "turn_left", "turn_right"]


def test_arms_relations_are_bound_to_the_parameters_of_their_types() -> None:
    """A relation ARMS names by types is said over the action's first free parameters of each type, so
    (adjacent cell cell direction) on move_forward(cell, cell, direction) is (adjacent ?x0 ?x1 ?x2); on a turn,
    which has no cell, it cannot be said."""
    from macq.extract import LearnedAction, Model

    from grail.field.learners import typed_domain

    move = LearnedAction("move_forward", ["cell", "cell", "direction"],
                         precond={"(at cell)", "(adjacent cell cell direction)", "(facing direction)"},
                         add={"(at cell)"}, delete=set())
    text = typed_domain(Model(set(), {move}), "grail_maze")
    domain = parse_domain_text(text)
    assert [str(a.name) for a in domain.actions] == ["move_forward"]
    assert "(adjacent ?x0 ?x1 ?x2)" in text and "(at ?x0)" in text and "(facing ?x2)" in text
    turn = LearnedAction("turn_left", ["direction", "direction"], precond={"(adjacent cell cell direction)"},
                         add=set(), delete=set())
    with pytest.raises(PlanningError, match=r"names a cell the action has no parameter for"):
        typed_domain(Model(set(), {move, turn}), "grail_maze")


def test_macq_amdn_and_slaf_report_their_own_errors(walked) -> None:
    """AMDN's tokenizer reads each action's true preconditions, which an observed action has none of: macq's own
    error is the result. SLAF takes one trace and says so for two; on one short trace it learns each step's effect."""
    maze, traces = walked
    amdn = learn("amdn", traces, "grail_maze")
    assert amdn.domain_text is None and amdn.note.startswith("macq amdn: TypeError: ")
    slaf = learn("slaf", traces, "grail_maze")
    assert slaf.domain_text is None and slaf.note == "macq slaf: Exception: The SLAF extraction technique only takes one trace."
    short = random_walk(maze, MOVES, 4, random.Random(0))
    one = learn("slaf", [short], "grail_maze", time_limit_s=120)
    domain = parse_domain_text(one.domain_text)
    assert one.actions == len(domain.actions) == len({(s.action, s.args) for s in short.steps if s.action})
    first = short.steps[0]
    name = "__".join([first.action, "_".join(first.args)])
    action = next(a for a in domain.actions if str(a.name) == name)
    assert "(at " in str(action.effect) or "(facing " in str(action.effect)


def test_a_learner_past_its_time_limit_is_stopped_and_said_so(walked) -> None:
    """SLAF on a 300-step walk does not end in a second of CPU: the kernel stops its process and the outcome says why."""
    _, traces = walked
    learned = learn("slaf", traces[:1], "grail_maze", time_limit_s=1)
    assert learned.domain_text is None
    assert learned.note == "macq slaf did not end within 1 s of CPU (field.learner_time_limit_s)" and learned.stopped


@pytest.mark.slow
def test_the_field_table_drives_every_systems_plans(warm_outputs: Path) -> None:
    """`grail experiment=field` on open 3x3 mazes, where the walks' mazes have the evaluation mazes' layout:
    Observer's ground domain solves every maze and the robot drives its plans in PyBullet to every goal, as it
    does GRAIL's; each other learner's row states its own failure, and the learning curve says where each stands."""
    result = run_grail("experiment=field", "tracking.enabled=false", "symbols.candidates.policy=sample",
                       "figures=false", "task.n=4", "task.rows=3", "task.cols=3", "task.blocked_fraction=0",
                       "task.min_distance=4", "field.traces=2", "field.walk_length=100",
                       "field.learner_time_limit_s=10", "field.larger=1", "field.larger_size=8",
                       "field.bfgp.program_lines=3", "field.bfgp.synthesis_time_limit_s=10",
                       outputs=warm_outputs, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    (run_dir,) = [p for p in (warm_outputs / "runs").glob("*/*") if p.is_dir()]
    table = pd.read_csv(run_dir / "field" / "table.csv", dtype=str).set_index("system")
    grail = table.loc["GRAIL domain (LLM-written PDDL)"]
    assert (grail["mazes solved"], grail["semantic gate"], grail["driven"]) == ("4/4", "passed", "4/4")
    observer = table.loc[LEARNERS["observer"]]
    assert observer["mazes solved"] == "4/4" and observer["driven"] == "4/4"
    assert observer["semantic gate"].startswith("failed: The domain has no action named move_forward")
    assert table.loc[LEARNERS["amdn"]]["semantic gate"].startswith("no domain: macq amdn: TypeError")
    assert table.loc[LEARNERS["slaf"]]["semantic gate"] == ("no domain: macq slaf did not end within 10 s of CPU "
                                                             "(field.learner_time_limit_s)")
    assert table.loc[LEARNERS["locm"]]["semantic gate"].startswith("failed: Fast Downward rejected the domain")
    driven = pd.read_csv(run_dir / "field" / "driven" / "observer" / "execution.csv")
    assert len(driven) == 4 and driven["success"].all() and not driven["entered_blocked"].any()
    curve = pd.read_csv(run_dir / "field" / "learning_curve.csv")
    assert set(curve["learner"]) == set(LEARNERS) and curve["traces"].max() == 2
    line = next(s for s in result.stdout.splitlines() if "traces until every maze is solved:" in s)
    assert "GRAIL domain 0; observer " in line and "amdn more than 2" in line
    assert "slaf not known (it did not end on 1 trace)" in line  # a learner stopped once is not given more traces
