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
   numbers and function names of a traceback, names not defined), finds the functions of its
   previous program the feedback points at, and rewrites the first of them that differs from how
   it writes that function (or adds a function the feedback says is missing), together with every
   function, table and import the new text needs that the program lacks (a program it did not
   write has none of them), and names each in its note. A function the feedback does not point at
   is left as it was; when it finds nothing to change it says so and returns the same program. It
   never learns which mistake a program holds.

The setting ``genplan_mistake`` makes the FIRST program carry one realistic mistake (see
:data:`~grail.offline.mistakes.MISTAKES`; each produces one feedback category); the debugging
that follows is the same evidence-driven one.
"""

from __future__ import annotations

import re
from typing import Any

from grail.offline.genplan_domain import DomainModel, GenplanPromptError, read_domain, summary
from grail.offline.genplan_program import program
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


def functions_of(program_text: str) -> dict[str, str]:
    """Each top-level function of a program: name -> its text (from ``def`` to the next top-level line)."""
    lines, found, current = program_text.splitlines(keepends=True), {}, None
    for line in lines:
        header = re.match(r"def (\w+)\(", line)
        if header:
            current = header.group(1)
            found[current] = line
        elif current and (not line.strip() or line[0].isspace()):
            found[current] += line
        else:
            current = None
    return {name: text.rstrip("\n") + "\n" for name, text in found.items()}


def top_level_of(program_text: str) -> dict[str, str]:
    """Each top-level statement a program defines by name: functions, assignments (a table written over
    several indented lines too) and imports (``from collections import deque`` defines deque)."""
    found, current = {}, None
    for line in program_text.splitlines(keepends=True):
        header = re.match(r"def (\w+)\(|([A-Za-z_]\w*)\s*=(?!=)|from \S+ import (\w+)$|import (\w+)$", line.rstrip())
        if header:
            current = next(group for group in header.groups() if group)
            found[current] = line
        elif current and (not line.strip() or line[0].isspace() or line[0] in ")]}"):
            found[current] += line
        else:
            current = None
    return {name: text.rstrip("\n") + "\n" for name, text in found.items()}


def _needed(texts: list[str], own: dict[str, str], have: dict[str, str]) -> list[str]:
    """The names of ``own`` that the texts use, directly or through each other, and the program lacks."""
    needed: list[str] = []
    pending = list(texts)
    while pending:
        text = pending.pop()
        for name in own:
            if name not in have and name not in needed and re.search(r"\b" + re.escape(name) + r"\b", text):
                needed.append(name)
                pending.append(own[name])
    return needed


def _missing_names(feedback: str) -> list[str]:
    """Names the feedback says are not defined (NameError, or a program without get_plan)."""
    names = re.findall(r"name '(\w+)' is not defined", feedback)
    if re.search(r"code block defining get_plan|no function get_plan|has no get_plan", feedback):
        names.append("get_plan")
    return list(dict.fromkeys(names))


def debug(domain: DomainModel, previous: str, feedback: str) -> str:
    """The reply to a debug request: the functions the feedback points at, rewritten where they differ
    from how this responder writes them; missing functions it names, added. Nothing else changes.

    What it sees: the previous program and the feedback. It does not know which mistake a
    program holds; a function the feedback does not point at is left as it was.
    """
    own = functions_of(program(domain))
    have = functions_of(previous)
    suspects = implicated(feedback, previous)
    if suspects and not any(name in have for name in suspects) and "get_plan" in have:
        suspects.append("get_plan")  # a program it did not write has none of them: its entry point makes the plan
    missing = [name for name in _missing_names(feedback) if name in own and name not in have]
    rewritten = next((name for name in suspects if name in own and name in have and have[name] != own[name]), None)
    category = re.search(r"Failure category: ([^\n.]+)", feedback)
    note = (f"Debug (offline skill genplan_debug). Read from the feedback: category "
            f"{category.group(1) if category else 'none'}; it points at "
            f"{', '.join(suspects) or 'no function'}" + (f"; missing: {', '.join(missing)}" if missing else "") + ".")
    if rewritten is None and not missing:
        return (f"{note} I do not see what to change there, so the program is the same.\n\n{_fenced(previous)}")
    fixed = previous
    if rewritten:
        fixed = fixed.replace(have[rewritten], own[rewritten], 1)
    for name in missing:
        fixed = fixed.rstrip("\n") + "\n\n\n" + own[name]
    mine = top_level_of(program(domain))
    inserted = [own[name] for name in [*([rewritten] if rewritten else []), *missing]]
    needs = [name for name in _needed(inserted, mine, top_level_of(previous)) if name not in missing]
    head = [mine[name] for name in needs if not mine[name].startswith("def ")]  # imports and tables first
    fixed = "".join(head) + ("\n" if head else "") + fixed
    for name in needs:
        if mine[name].startswith("def "):
            fixed = fixed.rstrip("\n") + "\n\n\n" + mine[name]
    changes = ([f"rewrote {rewritten}"] if rewritten else []) + [f"added {name}" for name in missing]
    if needs:
        changes.append(f"added what that needs and the program lacked: {', '.join(needs)}")
    refused = re.search(r"does not allow: importing (\w+)", feedback)
    if refused:  # an import the sandbox refuses goes, once nothing left uses the module
        module = refused.group(1)
        pattern = re.compile(r"^(?:import " + re.escape(module) + r"\b.*|from " + re.escape(module) + r"\b.*)\n", re.M)
        kept = pattern.sub("", fixed)
        alias = re.search(r"^import " + re.escape(module) + r" as (\w+)", fixed, re.M)
        if kept != fixed and not re.search(r"\b" + re.escape(alias.group(1) if alias else module) + r"\.", kept):
            fixed = kept
            changes.append(f"removed the import of {module}, which the sandbox refuses and nothing left uses")
    return f"{note} Changed: {'; '.join(changes)}. Here is the corrected program.\n\n{_fenced(fixed)}"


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
    if is_code_request(last):
        faults = frozenset({mistake} - {"none"})
        return "Here is the program, following the strategy above.\n\n" + _fenced(program(domain, faults))
    programs = [found.group(1) for m in messages if m.get("role") == "assistant"
                for found in [_PYTHON_BLOCK.search(str(m.get("content") or ""))] if found]
    if not programs:
        raise GenplanPromptError("a debug request without an earlier program in the conversation")
    return debug(domain, programs[-1], last)


class GenplanSkill:
    """Answers the generalized-planner prompts (strategy, code, debug); see the module docstring."""

    name = "genplan"

    def __init__(self, settings: OfflineSettings) -> None:
        self.mistake = settings.genplan_mistake

    def matches(self, prompt_text: str) -> bool:
        return is_strategy_request(prompt_text) or is_code_request(prompt_text) or is_debug_request(prompt_text)

    def answer(self, prompt_text: str, rng: Any, conversation: list[dict]) -> str:
        return answer_conversation(plain_conversation(conversation), self.mistake)
