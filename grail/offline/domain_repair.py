"""Offline responder skill: repair a PDDL domain from the checker's feedback alone (NOT a language model).

It sees only the conversation: the original domain request, its own earlier reply and the
feedback text. It reads what the feedback names and edits the earlier domain accordingly:

- parentheses that do not balance: close the ones never closed, or drop the ')' the parser
  stumbled after; a line of prose the parser names: delete it (and the prose after it);
- a predicate used but not declared: declare it as the request states it, or, when the request
  names no such predicate, use the request's predicate that plays the same part (a "free" cell is
  an "open" one), else declare it with the arity used;
- a predicate used with the wrong number of arguments: add the action's parameter of the
  missing type (or drop the extra arguments);
- a parameter of an undeclared type: give it the type its uses demand; no (:types ...): declare
  the types used;
- a missing action: write it from the meaning the request states (or say why it cannot);
  an action no robot action corresponds to: drop it;
- a semantic disagreement: a move into a blocked cell gets the request's "may only be in"
  precondition; a rotation's effect is set to the facing the robot reached from each heading;
  any other disagreement of an action is answered by writing that action again from its meaning.

- the causes the checker names: a character outside ASCII at a line and column (a space stands
  for a Unicode space, an invisible one is dropped), the domain's name, a requirement to add, an
  action defined twice (the copy goes), a key PDDL actions do not have, constants to declare
  with their type, arguments to put where their types are;
- an action that never applies, changes the world or may end in two places: written again from
  the meaning the request states.

Feedback that its own earlier reply contradicts (a predicate "not declared" that it declares, an
action it has called "missing", one the request states called "none of the robot's actions") is
refused, with the reason. Where the feedback names nothing of this, the reply says so and repeats
the domain unchanged. The reply starts with a note of what was read and what was changed (kept in
``domain_attempts/``); an edit that changed nothing is not claimed.
"""

from __future__ import annotations

import re

from grail.offline.domain_skill import (DomainPromptError, Environment, action_text, compose_domain,
                                        parse_actions, parse_environment, role_of)

_BLOCK = re.compile(r"```[a-zA-Z]*\s*\n(.*?)```", re.DOTALL)
_WHERE = r"line (\d+), column (\d+)"
_SEMANTIC = re.compile(r"^- (\S+) from (\S+) facing (\w+)(?: with (\S+) blocked)? (?:predicts (\S+) facing (\S+)|"
                       r"(allows \d+ outcomes) \([^)]*\)|is not applicable in the domain); the robot, driven with the '[^']*' primitive, "
                       r"(hit the wall of the blocked cell \S+ and stayed in|ended in) (\S+) facing (\w+)\.$",
                       re.MULTILINE)


def previous_domain(reply: str) -> str | None:
    """The domain in an earlier reply: a fenced block holding (define, else the text from (define on."""
    for block in _BLOCK.findall(reply) or [reply]:
        start = block.find("(define")
        if start >= 0:
            return block[start:]
    start = reply.find("(define")
    return reply[start:] if start >= 0 else None


def _end(text: str, start: int) -> int:
    """The index after the expression opening at ``text[start] == '('`` (the text's end if it never closes)."""
    depth = 0
    for index in range(start, len(text)):
        depth += {"(": 1, ")": -1}.get(text[index], 0)
        if depth == 0:
            return index + 1
    return len(text)


def _offset(text: str, line: int, column: int) -> int:
    lines = text.split("\n")
    return sum(len(x) + 1 for x in lines[: line - 1]) + column - 1


def _action_span(text: str, name: str) -> tuple[int, int] | None:
    found = re.search(r"\(:action\s+" + re.escape(name) + r"\s", text, re.IGNORECASE)
    return (found.start(), _end(text, found.start())) if found else None


def _field(text: str, span: tuple[int, int], key: str) -> tuple[int, int] | None:
    """The span of the expression after ``key`` (":precondition", ":effect", ...) inside an action."""
    found = re.compile(re.escape(key) + r"\s*\(", re.IGNORECASE).search(text, span[0], span[1])
    if not found:
        return None
    start = found.end() - 1
    return start, _end(text, start)


class _Repair:
    """One round of edits on the earlier domain, with a record of what was read and changed."""

    def __init__(self, domain: str, request: str) -> None:
        self.text = domain
        self.request = request
        self.read: list[str] = []
        self.changed: list[str] = []
        self.refused: list[str] = []
        self.rewritten: set[str] = set()  # actions written again from their meaning this round

    def env(self) -> Environment:
        return parse_environment(self.request)

    # -- syntax ---------------------------------------------------------------------------

    def parentheses(self, feedback: str) -> None:
        never = re.search(r"(\d+) '\(' never closed", feedback)
        extra = re.search(r"(\d+) '\)' more than '\('", feedback)
        parser = re.search(r"does not parse: " + _WHERE + r": unexpected '([^']*)'", feedback)
        if never:
            n = int(never.group(1))
            self.read.append(f"{n} '(' never closed")
            self.text = self.text.rstrip() + ")" * n + "\n"
            self.changed.append(f"closed them at the end ({')' * n})")
        elif extra and parser:
            self.read.append(f"{extra.group(1)} ')' too many; the parser stopped at line {parser.group(1)}, column "
                             f"{parser.group(2)} ('{parser.group(3)}')")
            cut = self.text.rfind(")", 0, _offset(self.text, int(parser.group(1)), int(parser.group(2))))
            if cut >= 0:
                self.text = self.text[:cut] + self.text[cut + 1:]
                line = self.text[:cut].count("\n") + 1
                self.changed.append(f"removed the ')' before it (line {line})")

    def hash_comments(self, feedback: str) -> None:
        found = re.search(r"does not parse: " + _WHERE + r": unexpected '#'", feedback)
        if not found:
            return
        self.read.append(f"line {found.group(1)} starts a '#' comment, which PDDL writes with ';'")
        lines = self.text.split("\n")
        changed = [n for n, line in enumerate(lines, start=1) if "#" in line.split(";", 1)[0]]
        for number in changed:
            lines[number - 1] = lines[number - 1].replace("#", ";", 1)
        self.text = "\n".join(lines)
        if changed:
            self.changed.append(f"wrote the '#' comments on line(s) {', '.join(map(str, changed))} with ';'")

    def prose(self, feedback: str) -> None:
        found = re.search(r"does not parse: " + _WHERE + r": unexpected '([A-Za-z][^']*)'", feedback)
        if not found:
            return
        lines = self.text.split("\n")
        number = int(found.group(1))
        if number > len(lines) or not re.match(r"\s*[A-Za-z#*]", lines[number - 1]):
            return
        self.read.append(f"line {number} is prose ('{found.group(3)}')")
        last = number
        while last < len(lines) and re.match(r"\s*([A-Za-z#*`]|$)", lines[last]) and not lines[last].strip().startswith("("):
            last += 1  # the prose paragraph it starts
        del lines[number - 1:last]
        self.text = "\n".join(lines)
        self.changed.append(f"deleted line(s) {number}-{last}" if last > number else f"deleted line {number}")

    # -- names, arities, types ------------------------------------------------------------

    def predicates(self, feedback: str) -> None:
        for name, used, arity in re.findall(r"predicate (\S+) is not declared in \(:predicates \.\.\.\); action \S+ "
                                            r"uses it as (\([^)]*\)), with (\d+) argument", feedback):
            env = self.env()
            self.read.append(f"predicate {name} is not declared (used as {used})")
            if self._declared(name):
                self.refused.append(f"{name}: my domain declares it in (:predicates ...), so the feedback does not "
                                    "hold there")
                continue
            if name in env.predicates:
                self._declare(name, env.predicates[name])
                self.changed.append(f"declared ({name} {self._signature(env.predicates[name])}) as the request states it")
                continue
            same = env.roles.get(role_of(name) or "")
            if same and same != name and len(env.predicates[same]) == int(arity):
                self.text = re.sub(r"\(" + re.escape(name) + r"(?=[\s)])", f"({same}", self.text)
                self.changed.append(f"used {same} instead: the request names no {name}, and {same} is its "
                                    f"predicate for that")
                continue
            args = used.strip("()").split()[1:]
            params = self._parameter_types()
            declared = [(a if a.startswith("?") else f"?x{i}", params.get(a, "object")) for i, a in enumerate(args)]
            self._declare(name, tuple(declared))
            self.changed.append(f"declared ({name} {self._signature(tuple(declared))}) with the arity used")

    def arities(self, feedback: str) -> None:
        pattern = (r"action (\S+) uses (\([^)]*\)) with (\d+) argument\(s\); (\S+) is declared with (\d+): "
                   r"\(\S+ ([^)]*)\)")
        for action, used, _, name, wanted, signature in re.findall(pattern, feedback):
            self.read.append(f"{used} in {action} needs {wanted} arguments")
            types = [t for _, t in re.findall(r"(\?\w+) - (\w+)", signature)]
            args = used.strip("()").split()[1:]
            span = _action_span(self.text, action)
            if span is None or len(types) != int(wanted):
                continue
            params = self._parameter_types(span)
            fixed = list(args[: len(types)])
            for kind in types[len(fixed):]:
                choice = next((p for p, t in params.items() if t == kind and p not in fixed), None)
                if choice is None:
                    break
                fixed.append(choice)
            if len(fixed) != len(types):
                self.refused.append(f"{action} has no parameter of the type for the missing argument of {name}")
                continue
            new = "(" + " ".join([name, *fixed]) + ")"
            body = self.text[span[0]:span[1]].replace(used, new)
            self.text = self.text[:span[0]] + body + self.text[span[1]:]
            self.changed.append(f"wrote {new} in {action}")

    def types(self, feedback: str) -> None:
        none_declared = "the domain has no (:types ...)" in feedback
        found = re.findall(r"the type (\w+) \(of (?:parameter (\?\w+) of action (\S+)|[^)]*)\) is not declared", feedback)
        if not found:
            return
        if none_declared:
            used = list(dict.fromkeys(re.findall(r"\s-\s+(\w+)", self.text)))
            self.read.append(f"no (:types ...), but the types {', '.join(used)} are used")
            self.text = re.sub(r"(\(:requirements[^)]*\)\n)", lambda m: m.group(1) + f"  (:types {' '.join(used)})\n",
                               self.text, count=1)
            self.changed.append(f"declared (:types {' '.join(used)})")
            return
        for kind, variable, action in found:
            span = _action_span(self.text, action) if action else None
            if span is None:
                continue
            self.read.append(f"{variable} of {action} has the undeclared type {kind}")
            wanted = self._type_from_uses(variable, span)
            if wanted is None:
                self.refused.append(f"no use of {variable} in {action} says which type it has")
                continue
            body = re.sub(re.escape(variable) + r"\s+-\s+" + re.escape(kind) + r"\b", f"{variable} - {wanted}",
                          self.text[span[0]:span[1]], count=1)
            self.text = self.text[:span[0]] + body + self.text[span[1]:]
            self.changed.append(f"gave {variable} of {action} the type {wanted} (what its predicates declare)")

    # -- actions --------------------------------------------------------------------------

    def missing_actions(self, feedback: str) -> list[str]:
        found = re.search(r"The domain has no action named ([\w, -]+);", feedback)
        if not found:
            return []
        names = [n.strip() for n in found.group(1).split(",")]
        self.read.append(f"no action named {', '.join(names)}")
        stated = {a.ident.lower(): a for a in parse_actions(self.request)}
        env, left_out = self.env(), []
        for name in names:
            if _action_span(self.text, name) is not None:
                self.refused.append(f"{name}: my domain has that action, so the feedback does not hold there")
                continue
            action = stated.get(name.lower())
            body = action_text(action, env) if action else None
            if body is None:
                reason = ("the request states no such action" if action is None else
                          "its motion does not end in a cell and a grid heading of this maze vocabulary")
                left_out.append(f"Left out: {name}: {reason}.")
                self.refused.append(f"{name} ({reason})")
                continue
            self.text = self.text.rstrip()
            self.text = self.text[:-1].rstrip() + "\n" + body + ")\n"
            self.changed.append(f"wrote {name} from the meaning the request states")
        return left_out

    def extra_actions(self, feedback: str) -> None:
        found = re.search(r"The domain has the action\(s\) ([\w, -]+), which are none of the robot's actions", feedback)
        if not found:
            return
        stated = {a.ident.lower() for a in parse_actions(self.request)}
        for name in (n.strip() for n in found.group(1).split(",")):
            span = _action_span(self.text, name)
            if span is None:
                continue
            self.read.append(f"{name} is none of the robot's actions")
            if name.lower() in stated:
                self.refused.append(f"{name}: the request states it as one of the robot's actions, so I keep it")
                continue
            start = self.text.rfind("\n", 0, span[0]) + 1
            self.text = self.text[:start] + self.text[span[1]:].lstrip(" ").removeprefix("\n")
            self.changed.append(f"removed {name}")

    # -- causes the checker names ----------------------------------------------------------

    def characters(self, feedback: str) -> None:
        for line, column, code, name in re.findall(r"^Line (\d+), column (\d+): U\+([0-9A-F]{4,6}) ([A-Z0-9 -]+), "
                                                   r"(?:an invisible character|a character outside ASCII)",
                                                   feedback, re.MULTILINE):
            self.read.append(f"U+{code} at line {line}, column {column}")
            offset = _offset(self.text, int(line), int(column))
            if offset >= len(self.text) or self.text[offset] != chr(int(code, 16)):
                self.refused.append(f"U+{code}: my domain has no such character at line {line}, column {column}")
                continue
            if "SPACE" in name and "ZERO WIDTH" not in name:
                self.text = self.text[:offset] + " " + self.text[offset + 1:]
                self.changed.append(f"wrote the U+{code} at line {line} as a plain space")
            elif "ZERO WIDTH" in name or name in ("BYTE ORDER MARK", "SOFT HYPHEN", "WORD JOINER", "ZERO WIDTH NO-BREAK SPACE"):
                self.text = self.text[:offset] + self.text[offset + 1:]
                self.changed.append(f"deleted the invisible U+{code} at line {line}")
            elif "DASH" in name or name in ("HYPHEN", "MINUS SIGN", "NON-BREAKING HYPHEN"):
                self.text = self.text[:offset] + "-" + self.text[offset + 1:]
                self.changed.append(f"wrote the U+{code} at line {line} as '-'")
            else:
                self.refused.append(f"U+{code} ({name.lower()}) at line {line}: I do not know which ASCII it stands for")

    def domain_name(self, feedback: str) -> None:
        found = re.search(r"The domain is named (\S+), but the problems are written for the domain (\S+) ", feedback)
        if not found:
            return
        have, wanted = found.groups()
        self.read.append(f"the domain must be named {wanted}, not {have}")
        renamed = re.sub(r"(\(define\s*\(domain\s+)" + re.escape(have) + r"(?=\s*\))", lambda m: m.group(1) + wanted,
                         self.text, count=1)
        if renamed != self.text:
            self.text = renamed
            self.changed.append(f"renamed the domain to {wanted}")

    def requirements(self, feedback: str) -> None:
        for requirement in dict.fromkeys(re.findall(r"which needs the requirement (:[\w-]+)", feedback)):
            self.read.append(f"{requirement} must be declared")
            found = re.search(r"\(:requirements\b", self.text, re.IGNORECASE)
            if found is None:
                self.refused.append(f"{requirement}: my domain has no (:requirements ...) to add it to")
                continue
            self.text = self.text[:found.end()] + f" {requirement}" + self.text[found.end():]
            self.changed.append(f"added {requirement} to (:requirements ...)")

    def duplicates(self, feedback: str) -> None:
        for name in re.findall(r"The action (\S+) is defined \d+ times", feedback):
            self.read.append(f"{name} is defined more than once")
            first = _action_span(self.text, name)
            copy = re.compile(r"\(:action\s+" + re.escape(name) + r"\s", re.IGNORECASE).search(self.text, first[1]) \
                if first else None
            if copy is None:
                self.refused.append(f"{name}: my domain defines it once")
                continue
            start = self.text.rfind("\n", 0, copy.start()) + 1
            line = self.text[:copy.start()].count("\n") + 1
            self.text = self.text[:start] + self.text[_end(self.text, copy.start()):].lstrip(" ").removeprefix("\n")
            self.changed.append(f"removed the second {name} (line {line})")

    def keywords(self, feedback: str) -> None:
        for action, wrong, right in re.findall(r"action (\S+) has the key (:[\w-]+), which PDDL actions do not have "
                                               r"\([^)]*\); it stands for (:[\w-]+)", feedback):
            self.read.append(f"{wrong} in {action} stands for {right}")
            fixed = re.sub(re.escape(wrong) + r"(?=[\s(])", right, self.text, count=1)
            if fixed != self.text:
                self.text = fixed
                self.changed.append(f"wrote {right} for {wrong} in {action}")

    def constants(self, feedback: str) -> None:
        found = re.search(r"declare \(:constants ([^()]+ - [\w-]+)\)", feedback)
        if not found:
            return
        self.read.append(f"the constants need their type ({found.group(1)})")
        fixed = re.sub(r"\(:constants[^()]*\)", f"(:constants {found.group(1)})", self.text, count=1)
        if fixed != self.text:
            self.text = fixed
            self.changed.append(f"declared (:constants {found.group(1)})")

    def argument_order(self, feedback: str) -> None:
        pattern = (r"Action (\S+) uses (\([^)]*\)): argument \d+, the parameter \S+, is of type \S+, but \S+ takes "
                   r"a \S+ there, as declared (\([^)]*\))")
        for action, used, declared in dict.fromkeys(re.findall(pattern, feedback)):
            self.read.append(f"the arguments of {used} in {action} are not where their types are")
            span = _action_span(self.text, action)
            wanted = [t for _, t in re.findall(r"(\?[\w-]+) - ([\w-]+)", declared)]
            args = used.strip("()").split()[1:]
            types = self._parameter_types(span) if span else {}
            by_type: dict[str, list[str]] = {}
            for arg in args:
                by_type.setdefault(types.get(arg, "?"), []).append(arg)
            if span is None or sorted(types.get(a, "?") for a in args) != sorted(wanted):
                self.refused.append(f"{used}: its arguments' types are not those {declared} takes")
                continue
            fixed = "(" + " ".join([used.strip("()").split()[0], *(by_type[k].pop(0) for k in wanted)]) + ")"
            body = self.text[span[0]:span[1]].replace(used, fixed)
            self.text = self.text[:span[0]] + body + self.text[span[1]:]
            self.changed.append(f"wrote {fixed} in {action}")

    def rewrite(self, feedback: str) -> None:
        """Actions that never apply, change the world or may end in two places: written again from their meaning."""
        names = re.findall(r"^Action (\S+) needs \(", feedback, re.MULTILINE)
        names += re.findall(r"^Action (\S+) changes the world", feedback, re.MULTILINE)
        names += re.findall(r"^- (\S+) from \S+ facing \w+, \S+ open ahead and \S+ (?:blocked|open) beyond it",
                            feedback, re.MULTILINE)
        stated = {a.ident.lower(): a for a in parse_actions(self.request)}
        for name in dict.fromkeys(names):
            span = _action_span(self.text, name)
            self.read.append(f"{name} does what the robot does not")
            body = action_text(stated[name.lower()], self.env()) if name.lower() in stated else None
            if span is None or body is None:
                self.refused.append(f"{name}: I cannot write it from its stated meaning")
                continue
            start = self.text.rfind("\n", 0, span[0]) + 1
            self.text = self.text[:start] + body + self.text[span[1]:]
            self.rewritten.add(name.lower())
            self.changed.append(f"wrote {name} again from the meaning the request states")

    # -- meaning --------------------------------------------------------------------------

    def semantics(self, feedback: str) -> None:
        cases: dict[str, list[tuple]] = {}
        for found in _SEMANTIC.finditer(feedback):
            cases.setdefault(found.group(1), []).append(found.groups())
        env = self.env() if cases else None
        for action, rows in cases.items():
            span = _action_span(self.text, action)
            if span is None or env is None or action.lower() in self.rewritten:
                continue
            # groups: action, start cell, start heading, blocked cell, predicted cell, predicted heading,
            # "allows N outcomes", how the robot ended, observed cell, observed heading
            walls = [r for r in rows if r[3] and r[7].startswith("hit the wall")]
            if walls and not any(r[6] for r in rows) and self._require_allowed(action, span, env):
                self.read.append(f"{action} enters a blocked cell ({walls[0][3]}); the robot hits its wall")
                continue
            if not any(r[6] for r in rows) and all(r[8] == r[1] for r in rows):  # the robot stayed: a rotation
                turns = {r[2]: r[9] for r in rows}
                self.read.append(f"{action} from " + ", ".join(f"{h} should face {o}" for h, o in turns.items()))
                self._set_facings(action, span, turns, env)
                continue
            many = next((r for r in rows if r[6]), None)
            self.read.append(f"{action} from {rows[0][1]} facing {rows[0][2]}: " + (
                f"the domain {many[6]} where the robot reaches one" if many else
                f"the robot ended in {rows[0][8]} facing {rows[0][9]}"))
            stated = {a.ident.lower(): a for a in parse_actions(self.request)}.get(action.lower())
            body = action_text(stated, env) if stated else None
            if body is None:
                self.refused.append(f"{action}: I cannot write it from its stated meaning")
                continue
            start = self.text.rfind("\n", 0, span[0]) + 1
            self.text = self.text[:start] + body + self.text[span[1]:]
            self.changed.append(f"wrote {action} again from the meaning the request states")

    def _require_allowed(self, action: str, span: tuple[int, int], env: Environment) -> bool:
        """Add the request's "may only be in" condition on the cell the action enters; False if it cannot."""
        effect = _field(self.text, span, ":effect")
        position = env.roles["position"]
        target = re.search(r"(?<!not )\(" + re.escape(position) + r" (\?\w+)\)",
                           self.text[effect[0]:effect[1]]) if effect else None
        pre = _field(self.text, span, ":precondition")
        if not (target and pre and env.allowed):
            return False
        cell = target.group(1)
        condition = " ".join(f"({p} {cell})" for p in env.allowed)
        condition = condition if len(env.allowed) == 1 else f"(or {condition})"
        old = self.text[pre[0]:pre[1]]
        if condition in old:
            return False  # already there: something else is wrong
        new = old[:-1].rstrip() + f" {condition})" if re.match(r"\(and[\s)]", old) else f"(and {old} {condition})"
        self.text = self.text[:pre[0]] + new + self.text[pre[1]:]
        self.changed.append(f"added {condition} to {action}'s precondition (the request: the robot may only be there)")
        return True

    def _set_facings(self, action: str, span: tuple[int, int], turns: dict[str, str], env: Environment) -> None:
        effect = _field(self.text, span, ":effect")
        heading = env.roles["heading"]
        kept = {}
        for found in re.finditer(r"\(when \(" + re.escape(heading) + r" (\w+)\)", self.text[effect[0]:effect[1]]):
            start = effect[0] + found.start()
            kept[found.group(1)] = self.text[start:_end(self.text, start)]
        for start, reached in turns.items():
            kept[start] = (f"(when ({heading} {start}) (and ({heading} {reached}) (not ({heading} {start}))))"
                           if reached != start else "")
        order = [d for d in env.directions if kept.get(d)]
        new = "(and\n" + "\n".join(f"      {kept[d]}" for d in order) + ")"
        self.text = self.text[:effect[0]] + new + self.text[effect[1]:]
        self.changed.append(f"set {action}'s effect to the facing the robot reached from each heading")

    # -- helpers --------------------------------------------------------------------------

    def _declared(self, name: str) -> bool:
        found = re.search(r"\(:predicates\b", self.text, re.IGNORECASE)
        section = self.text[found.start():_end(self.text, found.start())] if found else ""
        return re.search(r"\(\s*" + re.escape(name) + r"[\s)]", section[1:], re.IGNORECASE) is not None

    def _declare(self, name: str, params: tuple[tuple[str, str], ...]) -> None:
        atom = f"({name} {self._signature(params)})" if params else f"({name})"
        self.text = re.sub(r"\(:predicates", lambda m: f"(:predicates {atom}", self.text, count=1)

    def _signature(self, params: tuple[tuple[str, str], ...]) -> str:
        typed = "(:types" in self.text
        return " ".join(f"{v} - {t}" if typed else v for v, t in params)

    def _parameter_types(self, span: tuple[int, int] | None = None) -> dict[str, str]:
        where = self.text[span[0]:span[1]] if span else self.text
        types: dict[str, str] = {}
        for params in re.findall(r":parameters\s*\(([^)]*)\)", where):
            for names, kind in re.findall(r"((?:\?\w+\s+)+)-\s+(\w+)", params):
                types.update({n: kind for n in names.split()})
        return types

    def _type_from_uses(self, variable: str, span: tuple[int, int]) -> str | None:
        declared = {}
        for name, params in re.findall(r"\((\w[\w-]*)((?: \?\w+ - \w+)+)\)", self.text[: self.text.find("(:action")]):
            declared[name] = re.findall(r"\?\w+ - (\w+)", params)
        for name, args in re.findall(r"\((\w[\w-]*) ([^()]*)\)", self.text[span[0]:span[1]]):
            terms = args.split()
            if name in declared and variable in terms and len(terms) == len(declared[name]):
                return declared[name][terms.index(variable)]
        return None


def repair_domain(request: str, earlier_reply: str, feedback: str) -> str:
    """The reply to a repair request: the earlier domain edited where the feedback points, with a note."""
    domain = previous_domain(earlier_reply)
    if domain is None or "contains no PDDL domain" in feedback:
        composed = compose_domain(request)
        return ("Repair (offline skill pddl_repair). Read from the feedback: the reply held no PDDL domain. "
                f"Changed: wrote the whole domain from the request.\n\n```pddl\n{composed}```\n")
    repair = _Repair(domain, request)
    left_out: list[str] = []
    steps = (repair.characters, repair.parentheses, repair.hash_comments, repair.prose, repair.domain_name, repair.requirements,
             repair.duplicates, repair.keywords, repair.constants, repair.argument_order, repair.predicates,
             repair.arities, repair.types, repair.extra_actions, repair.missing_actions, repair.rewrite,
             repair.semantics)
    for step in steps:
        before, claimed = repair.text, len(repair.changed)
        try:
            left_out += step(feedback) or []
        except DomainPromptError as exc:
            repair.refused.append(str(exc))
        if repair.text == before and len(repair.changed) > claimed:  # never claim an edit the text does not show
            repair.refused += [f"{claim} (the edit changed nothing)" for claim in repair.changed[claimed:]]
            del repair.changed[claimed:]
    if not repair.read:
        note = ("Read from the feedback: nothing I can act on (it names no line and column, parenthesis, predicate, "
                "arity, type, action or disagreement with the simulator). The domain is unchanged.")
    elif repair.text == domain and not repair.changed:
        note = (f"Read from the feedback: {'; '.join(repair.read)}. Changed: nothing. Did not change: "
                f"{'; '.join(repair.refused) or 'nothing applied'}.")
    else:
        note = f"Read from the feedback: {'; '.join(repair.read)}. Changed: {'; '.join(repair.changed) or 'nothing'}."
        if repair.refused:
            note += f" Could not fix: {'; '.join(repair.refused)}."
    extra = "".join(f"{line}\n" for line in left_out)
    return f"Repair (offline skill pddl_repair). {note}\n{extra}\n```pddl\n{repair.text.rstrip()}\n```\n"
