"""The feedback loops fix mistakes nobody planted: each loop starts from a reply broken outside the responder.

A loopback OpenAI-compatible server (:class:`grail.tools.repairs.MutatingServer`) sends the
loop's first reply broken by a mutation of :mod:`grail.tools.mutations`; the offline responder
behind it sees only the conversation. Each mistake must be caught, its feedback must name it,
and the loop must end with an accepted domain or program, or with one clear line.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from grail.offline.domain_repair import repair_domain
from grail.tools.mutations import DOMAIN_MUTATIONS, PROGRAM_MUTATIONS
from grail.tools.repairs import domain_row, program_row

REPO = Path(__file__).resolve().parents[1]
BY_KIND = {m.kind: m for m in (*DOMAIN_MUTATIONS, *PROGRAM_MUTATIONS)}

# What the first round's feedback must say about each mistake (where it is, what is wrong).
DOMAIN_EVIDENCE = {
    "missing_paren": ["line 25, column 66", "1 '(' never closed"],
    "extra_paren": ["line 9, column 5: unexpected ':effect'", "1 ')' more than '('"],
    "prose_inside": ["line 10, column 1: unexpected 'now'", "(in: Now the two turns"],
    "unclosed_fence": ["unexpected 'each'", "expected <END-OF-FILE>"],
    "no_pddl": ["no PDDL domain"],
    "undeclared_predicate": ["predicate open is not declared", "line 8, column 75", "Got: open"],
    "renamed_predicate": ["predicate free is not declared", "(free ?to)"],
    "wrong_arity": ["uses (adjacent ?from ?to) with 2 argument(s); adjacent is declared with 3",
                    "Predicate 'adjacent' of arity 3 used with 2 arguments."],
    "undeclared_type": ["the type location (of parameter ?to of action move_forward) is not declared", "line 7"],
    "missing_types": ["the domain has no (:types ...)", "the type cell"],
    "undeclared_constant": ["Constant 'north' not defined", "line 14"],
    "missing_precondition": ["move_forward from cell0202 facing up with cell0102 blocked predicts cell0102 facing up; "
                             "the robot, driven with the 'move forward' primitive, hit the wall"],
    "inverted_effect": ["turn_left from cell0202 facing up predicts cell0202 facing right; the robot, driven with the "
                        "'turn left' primitive, ended in cell0202 facing left."],
    "missing_effect": ["predicts cell0202 facing left+up"],
    "no_op_action": ["move_forward from cell0202 facing up predicts cell0202 facing up; the robot, driven with the "
                     "'move forward' primitive, ended in cell0102 facing up."],
    "teleport": ["teleport, which are none of the robot's actions", "solved in 1 step(s): (teleport"],
    "missing_action": ["no action named turn_right"],
    "renamed_action": ["no action named move_forward", "moveforward, which are none of the robot's actions"],
}
PROGRAM_EVIDENCE = {
    "syntax_error": ["Failure category: syntax error.", "def apply_effects"],
    "exception": ["Failure category: exception.", "ValueError: too many values to unpack", "in read_problem"],
    "infinite_loop": ["Failure category: time-out.", "in search"],
    "ill_formed_step": ["Failure category: ill-formed plan step.", "?from"],
    "inapplicable_step": ["Failure category: inapplicable step.", "cannot be applied: its precondition"],
    "stops_short": ["Failure category: goal not reached.", "do not hold"],
    "no_get_plan": ["Failure category: no program.", "defining get_plan"],
}
UNREPAIRABLE = {"undeclared_constant"}  # the feedback names it; the responder has no skill for it (README)
NORMALIZED = {"unclosed_fence": "dropped the text around the (define ...) form inside its code block"}  # no round


@pytest.mark.parametrize("kind", sorted(NORMALIZED))
def test_a_slip_normalisation_fixes_costs_no_round(tmp_path: Path, kind: str) -> None:
    row = domain_row(BY_KIND[kind], tmp_path)
    assert not row.caught and row.repaired and row.rounds == 0, row
    assert (tmp_path / "domain_attempts" / "round0_normalized.txt").read_text() == f"- {NORMALIZED[kind]}\n"


def test_there_are_enough_mutation_kinds_and_each_has_its_evidence() -> None:
    assert len(DOMAIN_MUTATIONS) >= 15 and len(PROGRAM_MUTATIONS) >= 6
    assert set(DOMAIN_EVIDENCE) == {m.kind for m in DOMAIN_MUTATIONS}
    assert set(PROGRAM_EVIDENCE) == {m.kind for m in PROGRAM_MUTATIONS}


def test_the_responder_never_sees_the_mutation_library() -> None:
    for path in (REPO / "grail" / "offline").glob("*.py"):
        text = path.read_text()
        assert "grail.tools" not in text and "mutations" not in text.replace("grail.offline.mistakes", ""), path


def assert_caught_and_named(row, feedback_file: Path, evidence: list[str]) -> None:
    feedback = feedback_file.read_text()
    assert row.caught
    for text in evidence:
        assert text in feedback, (row.kind, feedback)


@pytest.mark.parametrize("kind", sorted(DOMAIN_EVIDENCE))
def test_each_domain_mistake_is_caught_named_and_repaired(tmp_path: Path, kind: str) -> None:
    row = domain_row(BY_KIND[kind], tmp_path, normalizing=kind not in NORMALIZED)
    assert_caught_and_named(row, tmp_path / "domain_attempts" / "round0_errors.txt", DOMAIN_EVIDENCE[kind])
    replies = sorted((tmp_path / "domain_attempts").glob("round*_reply.txt"))
    note = replies[1].read_text().splitlines()[0]  # the first repair says which skill answered and what it read
    assert note.startswith("Repair (offline skill pddl_repair). Read from the feedback:")
    if kind in UNREPAIRABLE:
        assert not row.repaired and row.rounds == 3
        assert "\n" not in row.error and row.error.startswith("no valid domain after 3 repair round(s); last error:")
        assert "nothing I can act on" in note
    else:
        assert row.repaired and row.rounds == 1, row
        assert "Changed:" in note and "nothing I can act on" not in note


@pytest.mark.parametrize("kind", sorted(PROGRAM_EVIDENCE))
def test_each_program_mistake_is_caught_named_and_repaired(tmp_path: Path, kind: str) -> None:
    row = program_row(BY_KIND[kind], tmp_path)
    assert_caught_and_named(row, tmp_path / "genplan" / "round0_feedback.txt", PROGRAM_EVIDENCE[kind])
    assert row.repaired and row.rounds == 1, row
    note = (tmp_path / "genplan" / "round1_reply.txt").read_text().splitlines()[0]
    assert note.startswith("Debug (offline skill genplan_debug). Read from the feedback: category ")
    assert "Changed: " in note


def test_feedback_that_names_nothing_is_answered_as_such() -> None:
    """The reply to a repair request whose feedback names nothing repeats the domain and says so."""
    from grail.offline.domain_skill import compose_domain
    from grail.tools.compose import PROMPTS, compose  # noqa: F401
    from grail.domain.generation import domain_prompt
    from grail.tools.repairs import default_symbols

    request = domain_prompt((PROMPTS / "domain.txt").read_text(), (PROMPTS / "maze_info.txt").read_text(),
                            default_symbols(), "grail_maze")
    domain = compose_domain(request)
    earlier = f"```pddl\n{domain}```"
    reply = repair_domain(request, earlier, "The banana is too yellow.")
    assert "nothing I can act on" in reply
    assert re.search(r"```pddl\n(.*?)```", reply, re.DOTALL).group(1).strip() == domain.strip()


def _request() -> str:
    from grail.domain.generation import domain_prompt
    from grail.tools.compose import PROMPTS
    from grail.tools.repairs import default_symbols

    return domain_prompt((PROMPTS / "domain.txt").read_text(), (PROMPTS / "maze_info.txt").read_text(),
                         default_symbols(), "grail_maze")


def _domain(reply: str) -> str:
    return re.search(r"```pddl\n(.*?)```", reply, re.DOTALL).group(1).strip()


def test_feedback_the_earlier_reply_contradicts_is_refused() -> None:
    """False feedback is not obeyed: the request states move_forward as the robot's; the reply declares open."""
    corpus = REPO / "tests" / "data" / "corpus" / "domains"
    earlier = (corpus / "13_not_blocked.txt").read_text()
    kept = repair_domain(_request(), earlier, "The domain has the action(s) move_forward, which are none of the "
                                              "robot's actions: no motor primitive drives them. Remove move_forward.")
    assert "(:action move_forward" in kept
    assert "move_forward: the request states it as one of the robot's actions, so I keep it" in kept
    declared = repair_domain(_request(), earlier, "predicate open is not declared in (:predicates ...); action "
                                                  "move_forward uses it as (open ?to), with 1 argument(s), at line 9.")
    assert "open: my domain declares it in (:predicates ...), so the feedback does not hold there" in declared
    assert _domain(declared) == _domain(earlier)
    missing = repair_domain(_request(), earlier, "The domain has no action named turn_left; one is needed per moving "
                                                 "action.")
    assert "turn_left: my domain has that action" in missing and _domain(missing) == _domain(earlier)


@pytest.mark.slow
def test_a_repair_claims_only_the_edits_its_domain_shows(tmp_path: Path) -> None:
    """For every hand-written first reply the checker refuses, the repair note's "Changed:" matches the diff."""
    from grail.domain.generation import check_domain
    from grail.domain.normalize import normalize
    from grail.tasks.maze import MazeTask
    from grail.tools.compose import drive, fast_downward
    from grail.tools.repairs import default_symbols

    task = MazeTask(n=2, rows=6, cols=6, blocked_fraction=0.3, min_distance=None, goal_facing=False, seed=0,
                    human_info="maze_info.txt", domain_name="grail_maze", training_size=6,
                    training_blocked_fraction=0.3)
    from grail.pddl.parse import extract_pddl
    from grail.stages.domain import SemanticGate

    gate = SemanticGate.for_symbols(default_symbols(), drive())
    checked = 0
    for entry in sorted((REPO / "tests" / "data" / "corpus" / "domains").glob("*.txt")):
        reply = entry.read_bytes().decode()
        for text in dict.fromkeys((normalize(reply, "grail_maze").text, extract_pddl(reply))):  # with and without
            errors = check_domain(text, task.problems(text), fast_downward(workers=2), default_symbols(), task,
                                  gates=[gate]).errors
            if errors is None:
                continue
            repaired = repair_domain(_request(), f"```pddl\n{text}```", errors)
            note = repaired.splitlines()[0]
            claims = note.split(" Changed: ", 1)[1].split(". ", 1)[0] if " Changed: " in note else "nothing"
            assert (claims == "nothing") == (_domain(repaired) == text.strip()), (entry.name, note)
            checked += 1
    assert checked >= 25


# hand-written first programs the debugger must repair in one round, and what the feedback's first line says
FOREIGN_PROGRAMS = {
    "04_call_syntax.txt": "Failure category: ill-formed plan step.",
    "08_init_as_dict.txt": "Failure category: exception.",
    "13_python2_print.txt": "Failure category: syntax error.",
    "06_imports_numpy.txt": "Failure category: exception.",
}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(FOREIGN_PROGRAMS))
def test_the_debugger_repairs_a_program_it_did_not_write(tmp_path: Path, name: str) -> None:
    """The first program is written by hand (tests/data/corpus/programs/); the note names each edit, and
    each name it says it added is in the corrected program and was not in the one it was sent."""
    from grail.offline.genplan_skill import top_level_of
    from grail.tools.mutations import Mutation
    from grail.tools.repairs import corpus_entries

    (entry,) = [e for e in corpus_entries("program") if e.name == name]
    row = program_row(Mutation("corpus", name, lambda _: _fenced_program(entry)), tmp_path)
    assert row.caught and row.feedback.startswith(FOREIGN_PROGRAMS[name]) and row.repaired and row.rounds == 1, row
    reply = (tmp_path / "genplan" / "round1_reply.txt").read_text()
    note = reply.splitlines()[0]
    before = top_level_of((tmp_path / "genplan" / "round0_program.py").read_text())
    after = top_level_of((tmp_path / "genplan" / "round1_program.py").read_text())
    added = note.split("added what that needs and the program lacked: ", 1)[1].split(";")[0].split(".")[0].split(", ")
    assert added and all(n in after and n not in before for n in added), note
    assert "rewrote get_plan" in note and before["get_plan"] != after["get_plan"]


def _fenced_program(entry: Path) -> str:
    return re.search(r"```python\n(.*?)```", entry.read_text(), re.DOTALL).group(1)
