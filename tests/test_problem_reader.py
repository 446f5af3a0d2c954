"""The fast validation path gives what the old one gave (issue 14).

Three things changed for speed, each checked here against the path it replaces, on the same inputs:

- problems are read by :mod:`grail.pddl.problem_reader` when they are plain, else by the ``pddl``
  library's lark parser: the two must build equal problems (to the type tags of every object) or
  fail with the same error, on every problem the tests use and on generated mazes;
- the validator replays a plainly read problem from plain data: its verdicts and failure texts must
  equal those from the lark parse, for Fast Downward's plans and for plans and domains with mistakes
  nobody planted in the responder (:mod:`grail.tools.mutations` and edited plans);
- Fast Downward's translator worker runs the search itself: the results must equal those of the
  search run from this process on the same translated tasks.
"""

from __future__ import annotations

import enum

import pytest
from pddl.core import Problem

import test_pddl
import test_pddl_inputs
from conftest import REPO
from grail.errors import PlanningError
from grail.pddl.fast_downward import clear_memo
from grail.tools.compose import fast_downward
from grail.pddl.parse import declared_constants, parse_domain_text, parse_problem_text, parse_problem_with_lark
from grail.pddl.problem_reader import PlainProblem
from grail.pddl.validate import validate_plan
from grail.tasks import color_maze, maze

N_MAZES = 120  # mazes solved and judged (and half as many read): each case is a few verdicts and parses


def canonical(value: object, seen: dict[int, tuple[object, object]] | None = None) -> object:
    """Everything a problem holds, as nested tuples: objects with their type tags, every term of every atom.
    ``seen`` holds what was already made, by object: a constant appears in many atoms, and is made once
    (with the object itself, which stays alive, so that its id is not reused by another during the call)."""
    seen = {} if seen is None else seen
    if id(value) in seen:
        return seen[id(value)][1]
    if isinstance(value, Problem):
        made = ("problem", *(canonical(getattr(value, field), seen) for field in
                             ("name", "domain_name", "requirements", "objects", "init", "goal", "metric")))
    elif isinstance(value, (set, frozenset)):
        made = ("set", tuple(sorted((canonical(item, seen) for item in value), key=repr)))
    elif isinstance(value, (list, tuple)):
        made = (type(value).__name__, tuple(canonical(item, seen) for item in value))
    elif isinstance(value, enum.Enum):
        made = ("enum", str(value.value))
    elif isinstance(value, (str, int, float)) or value is None:
        made = (type(value).__name__, value)
    else:
        made = (type(value).__name__, tuple((key, canonical(item, seen)) for key, item in sorted(vars(value).items())))
    seen[id(value)] = (value, made)
    return made


def outcome(parse, text: str, *args: object) -> tuple:
    try:
        return ("parsed", canonical(parse(text, *args)))
    except (PlanningError, ValueError) as error:
        return ("refused", type(error).__name__, str(error))


def corpus() -> dict[str, str]:
    """Every problem text the PDDL tests use, by where it comes from."""
    texts = {str(path.relative_to(REPO)): path.read_text() for path in sorted((REPO / "tests" / "data").rglob("p*.pddl"))}
    for module in (test_pddl, test_pddl_inputs):
        for name, value in vars(module).items():
            if isinstance(value, str) and "(problem" in value.lower():
                texts[f"{module.__name__}.{name}"] = value
    for goal, text in test_pddl_inputs.ROOMS_GOALS.items():
        texts[f"rooms goal {goal}"] = test_pddl_inputs.rooms_problem("p", text)
    for case, (_, problems, _, _) in test_pddl_inputs.MALFORMED.items():
        for name, text in problems.items():
            if isinstance(text, str):
                texts[f"malformed {case} {name}"] = text
    return texts


# Where a plain reader could go wrong: each must give what lark gives (a problem, or the same refusal).
BASE = "(define (problem p) (:domain d) (:objects a b - t c) (:init (on a b) (free c)) (:goal (and (on b a))))"
VARIANTS = {
    "as given": BASE,
    "upper case and comments": "; a note (with parentheses\n" + BASE.upper().replace("(:INIT", "(:INIT ; here\n"),
    "no objects": "(define (problem p) (:domain d) (:init (on a b)) (:goal (on b a)))",
    "empty objects, init and goal": "(define (problem p) (:domain d) (:objects) (:init) (:goal (and)))",
    "requirements": BASE.replace("(:objects", "(:requirements :strips :typing) (:objects"),
    "empty requirements": BASE.replace("(:objects", "(:requirements) (:objects"),
    "unknown requirement": BASE.replace("(:objects", "(:requirements :teleporting) (:objects"),
    "negated init and goal": BASE.replace("(free c)", "(not (free a))").replace("(on b a)", "(not (on b a))"),
    "nested and": BASE.replace("(and (on b a))", "(and (and (on b a) (free c)) (and))"),
    "duplicate object": BASE.replace("a b - t c", "a b - t a"),
    "object of two types": BASE.replace("a b - t c", "a - t a - u"),
    "type after type": BASE.replace("a b - t c", "a - t - u c"),
    "dangling type separator": BASE.replace("a b - t c", "a b -"),
    "type object": BASE.replace("a b - t c", "a b - object c"),
    "either": BASE.replace("a b - t c", "a b - (either t u) c"),
    "keyword as object": BASE.replace("a b - t c", "a b - t and"),
    "keyword as predicate": BASE.replace("(free c)", "(either c)"),
    "number in init": BASE.replace("(free c)", "(= (level) 3)"),
    "variable in init": BASE.replace("(free c)", "(free ?c)"),
    "name with a dot": BASE.replace("(free c)", "(free c.1)"),
    "or goal": BASE.replace("(and (on b a))", "(or (on b a) (free c))"),
    "equality goal": BASE.replace("(and (on b a))", "(= a b)"),
    "goal before init": "(define (problem p) (:domain d) (:objects a b) (:goal (on b a)) (:init (on a b)))",
    "metric": BASE[:-1] + " (:metric minimize (total-cost)))",
    "unbalanced": BASE[:-1],
    "one too many": BASE + ")",
    "two problems": BASE + BASE,
    "empty atom": BASE.replace("(free c)", "()"),
    "no goal": "(define (problem p) (:domain d) (:objects a) (:init (on a a)))",
}


def generated_problems() -> dict[str, str]:
    """Mazes as the maze and colour-maze tasks write them: typed or not, with and without domain constants."""
    domain = (REPO / "tests" / "data" / "maze_domain.pddl").read_text()
    texts = {}
    for i, m in enumerate(maze.generate_mazes(n=N_MAZES // 2, rows=7, cols=7, seed=3, goal_facing=True)):
        typed, constants = i % 3 != 0, declared_constants(domain) if i % 2 else ()
        texts[f"maze {i}"] = maze.to_problem_pddl(m, "simple_maze", f"m{i}", typed, constants)
    for i, m in enumerate(color_maze.generate_color_mazes(n=20, rows=6, cols=6, seed=1)):
        texts[f"colour maze {i}"] = color_maze.to_problem_pddl(m, "grail_color_maze", f"c{i}", i % 2 == 0)
    return texts


def test_the_plain_reader_builds_what_the_lark_parser_builds_or_leaves_it_to_lark() -> None:
    texts = {**corpus(), **{f"variant {k}": v for k, v in VARIANTS.items()}, **generated_problems()}
    assert len(texts) >= 130
    for where, text in texts.items():
        assert outcome(parse_problem_text, text) == outcome(parse_problem_with_lark, text), where
    for where, text in texts.items():  # with the requirements a domain declares, as the analysis passes them
        required = [":strips", ":typing"]
        assert outcome(parse_problem_text, text, required) == outcome(parse_problem_with_lark, text, required), where
    # The fast path is really taken for plain problems, and really left for the rest.
    assert all(isinstance(parse_problem_text(text), PlainProblem) for text in generated_problems().values())
    assert not isinstance(parse_problem_text(VARIANTS["or goal"]), PlainProblem)
    assert str(parse_problem_text(VARIANTS["or goal"]).goal) == "(or (on b a) (free c))"


def plan_mistakes(plan: tuple[str, ...]) -> dict[str, list[str]]:
    """Plans wrong in the ways a generalized planner's are: short, reordered, padded, misnamed, malformed."""
    steps = list(plan)
    middle = len(steps) // 2
    return {
        "as planned": steps,
        "last step dropped": steps[:-1],
        "middle step dropped": steps[:middle] + steps[middle + 1:],
        "two steps swapped": steps[:middle] + steps[middle:middle + 2][::-1] + steps[middle + 2:],
        "first step twice": steps[:1] + steps,
        "unknown object": [steps[0].replace("cell", "cel", 1)] + steps[1:],
        "unknown action": ["(jump)"] + steps,
        "wrong arity": [steps[0].rsplit(" ", 1)[0] + ")"] + steps[1:],
        "malformed": ["(move (x))"] + steps,
        "upper case, comments, blank lines": [s.upper() for s in steps] + ["", "; cost = 99 (unit cost)"],
    }


@pytest.fixture(scope="module")
def maze_plans() -> tuple[str, list[str], list]:
    """The accepted default domain (as the domain loop gives it), maze problems for it and Fast Downward's plans."""
    from grail.domain.generation import domain_prompt
    from grail.offline.domain_skill import compose_domain
    from grail.templates import load_template
    from grail.tools.compose import PROMPTS
    from grail.tools.repairs import default_symbols

    domain = compose_domain(domain_prompt(load_template(PROMPTS, "domain.txt"), load_template(PROMPTS, "maze_info.txt"),
                                          default_symbols(), "grail_maze"))
    constants = declared_constants(domain)
    problems = [maze.to_problem_pddl(m, "grail_maze", f"maze{i:03d}", True, constants)
                for i, m in enumerate(maze.generate_mazes(n=N_MAZES, rows=7, cols=7, seed=5))]
    clear_memo()
    results = fast_downward().solve_many(domain, problems, progress=False)
    return domain, problems, results


def test_the_worker_searches_as_this_process_searches_the_same_translated_tasks(maze_plans) -> None:
    domain, problems, in_worker = maze_plans
    clear_memo(translations=False)  # the tasks stay translated: this time the search runs from this process
    here = fast_downward().solve_many(domain, problems, progress=False)
    assert sum(r.solved for r in in_worker) == len(problems)
    for a, b in zip(in_worker, here):
        assert (a.status, a.plan, a.cost, a.ground_actions, a.exit_code) == (b.status, b.plan, b.cost,
                                                                          b.ground_actions, b.exit_code)


def verdict(domain, problem, plan) -> object:
    try:
        return validate_plan(domain, problem, plan)
    except PlanningError as error:
        return f"PlanningError: {error}"


def test_verdicts_from_the_plain_reading_equal_those_from_the_lark_parse(maze_plans) -> None:
    from grail.tools.mutations import DOMAIN_MUTATIONS, MutationMissed
    from grail.tools.repairs import domain_of

    domain_text, problems, results = maze_plans
    domains = {"accepted": parse_domain_text(domain_text)}
    for mutation in DOMAIN_MUTATIONS:
        try:
            domains[mutation.kind] = parse_domain_text(domain_of(mutation.apply(domain_text)))
        except (MutationMissed, ValueError, PlanningError):
            continue  # a domain that does not parse (or has no PDDL block) has no plans to judge
    assert len(domains) >= 8
    judged, invalid = 0, 0
    for i, (text, result) in enumerate(zip(problems, results)):
        plain, lark = parse_problem_text(text), parse_problem_with_lark(text)
        assert isinstance(plain, PlainProblem) and not isinstance(lark, PlainProblem)
        mistakes = plan_mistakes(result.plan)
        for name, domain in domains.items():
            for mistake, plan in (mistakes.items() if name == "accepted" or i % 8 == 0 else [("as planned", result.plan)]):
                old, new = verdict(domain, lark, plan), verdict(domain, plain, plan)
                assert new == old, (i, name, mistake)
                judged += 1
                invalid += not getattr(new, "valid", False)
        assert validate_plan(domains["accepted"], plain, result.plan).valid
    assert judged > 2500 and invalid > 1000  # many verdicts, and many of them failures with their texts
