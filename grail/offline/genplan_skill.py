"""Offline responder skill for the generalized-planner prompts (NOT a language model).

It answers the three prompts of the Silver et al. (2024) style dialogue, from their text only:

1. the strategy request (``prompts/genplan_strategy.txt``): it reads the PDDL domain written in
   the prompt (its own small s-expression reader, not the framework's parser), and replies with a
   summary of each action (what it needs, what it changes) and a strategy in words;
2. the code request (``prompts/genplan.txt``): it writes a Python ``get_plan(objects, init,
   goal)`` that holds the domain's actions as data and does a breadth-first search over the
   problem's own atoms. The code is generic: nothing in it knows about mazes, cells or
   directions; another domain gives another ``ACTIONS`` table;
3. a debug request (``prompts/genplan_debug.txt``): it reads the feedback (the category, the line
   numbers and function names of a traceback), finds the function of its previous program the
   feedback points at, and rewrites that function. A function the feedback does not point at is
   left as it was; when it finds nothing to change it says so and returns the same program.

The setting ``genplan_mistake`` makes the FIRST program carry one realistic mistake (see
:data:`~grail.offline.mistakes.MISTAKES`; each produces one feedback category). ``walk`` goes through all of them: the
program of attempt k (counted from the conversation) carries the k-th mistake, while the fix of
the previous one is still derived from the feedback, so every category is met once in turn.
"""

from __future__ import annotations

import re
from typing import Any

from grail.offline.genplan_domain import GenplanPromptError, read_domain, summary
from grail.offline.genplan_program import faults_in, program
from grail.offline.mistakes import MISTAKES
from grail.offline.settings import OfflineSettings, plain_conversation

# Which functions each feedback category makes the responder look at (a traceback adds its own).
_SUSPECTS: dict[str, tuple[str, ...]] = {
    "syntax error": (),
    "exception": ("read_problem",),
    "time-out": ("search",),
    "ill-formed plan step": ("format_step", "get_plan"),
    "inapplicable step": ("bindings", "successors", "apply_effects"),
    "goal not reached": ("extract_plan", "search", "goal_reached"),
    "no program": (),
}

_STRATEGY_MARK = "summarize the domain"
_CODE_MARK = "def get_plan(objects"
_DEBUG_MARK = "Failure category:"
_PYTHON_BLOCK = re.compile(r"```python\s*\n(.*?)```", re.DOTALL)


def is_strategy_request(text: str) -> bool:
    return _STRATEGY_MARK in text and "```pddl" in text


def is_code_request(text: str) -> bool:
    return _CODE_MARK in text and "get_plan" in text and _DEBUG_MARK not in text


def is_debug_request(text: str) -> bool:
    return _DEBUG_MARK in text and "Correct the program" in text


def _function_at(program_text: str, line: int) -> str | None:
    """The name of the top-level function whose body holds the given 1-based line."""
    lines = program_text.splitlines()
    for number in range(min(line, len(lines)), 0, -1):
        found = re.match(r"def (\w+)\(", lines[number - 1])
        if found:
            return found.group(1)
        if lines[number - 1] and not lines[number - 1][0].isspace() and number != line:
            return None  # reached top-level code that is not a function
    return None


def implicated(feedback: str, previous_program: str) -> list[str]:
    """The functions the feedback points at, the most likely first.

    A syntax error points at the function holding its line; an exception at the functions of its
    traceback, innermost first; a time-out at the search loop first, then its traceback; the
    other categories at the functions that make that part of a plan (:data:`_SUSPECTS`).
    """
    category_found = re.search(r"Failure category: ([^\n.]+)", feedback)
    category = category_found.group(1).strip().lower() if category_found else ""
    traced = [name for line in re.findall(r'File "program\.py", line (\d+)', feedback)
              for name in [_function_at(previous_program, int(line))] if name]
    traced.reverse()  # innermost frame first
    if category == "syntax error":
        names = traced[:1]
    elif category == "time-out":
        names = [*_SUSPECTS[category], *traced]
    else:
        names = [*traced, *_SUSPECTS.get(category, ())]
    ordered: list[str] = []
    for name in names:
        if name not in ordered:
            ordered.append(name)
    return ordered


def _fenced(code: str) -> str:
    return f"```python\n{code}```\n"


def answer_conversation(messages: list[dict], mistake: str) -> str:
    """Reply to the strategy request, the code request or a debug request, from the conversation."""
    users = [m["content"] for m in messages if m.get("role") == "user"]
    request = next((u for u in users if is_strategy_request(u)), None)
    if request is None:
        raise GenplanPromptError("no strategy request with the PDDL domain in the conversation")
    domain = read_domain(request)
    last = users[-1]
    if is_strategy_request(last):
        return summary(domain)
    programs = [found.group(1) for m in messages if m.get("role") == "assistant"
                for found in [_PYTHON_BLOCK.search(str(m.get("content") or ""))] if found]
    walking = list(MISTAKES)[len(programs)] if mistake == "walk" and len(programs) < len(MISTAKES) else None
    if is_code_request(last):
        first = walking if mistake == "walk" else (None if mistake == "none" else mistake)
        faults = frozenset({first} - {None})
        return "Here is the program, following the strategy above.\n\n" + _fenced(program(domain, faults))
    if not programs:
        raise GenplanPromptError("a debug request without an earlier program in the conversation")
    previous = programs[-1]
    remaining = faults_in(previous)
    suspects = implicated(last, previous)
    fixed = next((f for name in suspects for f in remaining if MISTAKES[f][0] == name), None)
    if fixed is None:
        where = ", ".join(suspects) or "no function"
        return (f"The feedback points at {where}; I do not see what to change there, so the program is the same."
                f"\n\n{_fenced(previous)}")
    faults = (remaining - {fixed}) | ({walking} if walking else set())
    return (f"Thank you. The failure comes from {MISTAKES[fixed][0]}: {MISTAKES[fixed][1]}. "
            f"Here is the corrected program.\n\n" + _fenced(program(domain, frozenset(faults))))


class GenplanSkill:
    """Answers the generalized-planner prompts (strategy, code, debug); see the module docstring."""

    name = "genplan"

    def __init__(self, settings: OfflineSettings) -> None:
        self.mistake = settings.genplan_mistake

    def matches(self, prompt_text: str) -> bool:
        return is_strategy_request(prompt_text) or is_code_request(prompt_text) or is_debug_request(prompt_text)

    def answer(self, prompt_text: str, rng: Any, conversation: list[dict]) -> str:
        return answer_conversation(plain_conversation(conversation), self.mistake)
