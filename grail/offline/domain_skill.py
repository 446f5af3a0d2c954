"""Offline responder skills for the PDDL domain prompt and its repair (NOT a language model).

The domain is composed only from what the prompt states: the actions' names and physical
meanings (green part of the paper's Fig. 5D) and the human-provided environment text (blue part:
the predicates with their meanings, the directions in clockwise order, the PDDL requirements and
the domain name). A translation along a body axis becomes a move to the adjacent cell in the
direction that axis points relative to the facing; a rotation about z becomes a change of facing
whose sense follows the sign of the angular velocity by the right-hand rule (positive about an
up-pointing z is counter-clockwise seen from above); a null action is left out. A different set
of symbols, or a different environment text, gives a different domain.

Where the robot may go is read from the text's rule "the robot may only ever be in X, Y or Z":
each item names a one-cell predicate by the property its meaning states ("cell ?c is white"), and
a move needs its target cell to have one of them (a disjunction when there are several). Without
such a rule, the predicate whose meaning says a cell "is open" or "free" is the condition.

A settings switch (``domain_mistake``) makes the FIRST answer of a conversation contain one
realistic mistake, so that the repair loop is exercised; a repair request (a conversation that
already holds an answer) is answered by composing the domain again from the original request.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from grail.offline.settings import OfflineSettings, plain_conversation


_ACTION_LINE = re.compile(r'^- "(?P<name>[^"]+)" \[(?P<ident>[A-Za-z][A-Za-z0-9_]*)\]: (?P<rest>.*)$', re.MULTILINE)
_MOTION = re.compile(r"(positive|negative) (x|y|z) body axis (linear|angular) velocity")
_PREDICATE_LINE = re.compile(r"^- \((?P<name>[A-Za-z][\w-]*)(?P<params>(?: \?\w+ - \w+)*)\): (?P<meaning>.+)$",
                             re.MULTILINE)
_DIRECTIONS = re.compile(r"constants ((?:\w+, )+\w+) and (\w+), in clockwise order")
_REQUIREMENTS = re.compile(r"requirements ((?::[\w-]+\s*)+)")
_DOMAIN_NAME = re.compile(r"Name the domain ([A-Za-z][\w-]*)")
_TYPES = re.compile(r"the types (\w+) and (\w+)")
_RULE = re.compile(r"the robot may only ever be in ([^.]+)\.", re.IGNORECASE)
_PROPERTY = re.compile(r"^cell \?\w+ is (\w+)", re.IGNORECASE)


class DomainPromptError(ValueError):
    """The prompt lacks something the responder needs (it then cannot answer, like a confused model)."""


@dataclass(frozen=True)
class StatedAction:
    name: str
    ident: str
    motions: tuple[tuple[int, str, str], ...]  # (sign, axis, linear|angular)
    is_null: bool


@dataclass(frozen=True)
class Environment:
    domain_name: str
    requirements: tuple[str, ...]
    types: tuple[str, ...]
    directions: tuple[str, ...]  # clockwise
    predicates: dict[str, tuple[tuple[str, str], ...]]  # name -> ((var, type), ...)
    roles: dict[str, str]  # position / heading / adjacency / passable -> predicate name
    allowed: tuple[str, ...] = ()  # predicates of the cells the robot may be in (any one suffices)


def is_domain_request(text: str) -> bool:
    return "Actions of the robot:" in text and "PDDL domain" in text


def is_repair_request(text: str) -> bool:
    return "PDDL domain you wrote does not work" in text


def parse_actions(text: str) -> list[StatedAction]:
    actions = []
    for m in _ACTION_LINE.finditer(text):
        meaning = m.group("rest").split("Motor primitive:")[0]
        motions = tuple((1 if s == "positive" else -1, axis, kind) for s, axis, kind in _MOTION.findall(meaning))
        actions.append(StatedAction(m.group("name"), m.group("ident"), motions,
                                    "null action" in m.group("rest") or not motions))
    if not actions:
        raise DomainPromptError("no actions listed in the domain prompt")
    return actions


def _role(meaning: str) -> str | None:
    """Which part a predicate plays, read from the meaning the human wrote for it."""
    text = meaning.lower()
    if "neighbour" in text or "adjacent" in text:
        return "adjacency"
    if "faces" in text or "facing" in text:
        return "heading"
    if "robot is in" in text or "robot is at" in text:
        return "position"
    if "is open" in text or "free" in text:
        return "passable"
    return None


def _allowed(text: str, properties: dict[str, str], roles: dict[str, str]) -> tuple[str, ...]:
    """The predicates named by the rule "the robot may only ever be in ...", in the rule's order.

    An item names the predicate whose stated property ("cell ?c is white") is one of its words;
    when the rule names none, the predicate whose meaning says a cell is open or free is used.
    """
    rule = _RULE.search(text)
    named: list[str] = []
    if rule:
        for item in re.split(r",|\bor\b|\band\b", rule.group(1)):
            words = set(re.findall(r"\w+", item.lower()))
            named += [name for name, prop in properties.items() if prop in words and name not in named]
    if named:
        return tuple(named)
    return (roles["passable"],) if "passable" in roles else ()


def parse_environment(text: str) -> Environment:
    predicates, roles, properties = {}, {}, {}
    for m in _PREDICATE_LINE.finditer(text):
        params = tuple(tuple(p.split(" - ")) for p in re.findall(r"\?\w+ - \w+", m.group("params")))
        predicates[m.group("name")] = params
        role = _role(m.group("meaning"))
        if role and role not in roles:
            roles[role] = m.group("name")
        prop = _PROPERTY.match(m.group("meaning"))
        if prop and len(params) == 1:
            properties[m.group("name")] = prop.group(1).lower()
    missing = {"position", "heading", "adjacency"} - set(roles)
    if missing:
        raise DomainPromptError(f"the environment text does not say which predicate gives the {sorted(missing)[0]}")
    directions_m = _DIRECTIONS.search(text)
    if not directions_m:
        raise DomainPromptError("the environment text does not list the directions in clockwise order")
    directions = tuple(d.strip() for d in directions_m.group(1).split(",")) + (directions_m.group(2),)
    name_m, req_m, types_m = _DOMAIN_NAME.search(text), _REQUIREMENTS.search(text), _TYPES.search(text)
    return Environment(
        domain_name=name_m.group(1) if name_m else "robot_domain",
        requirements=tuple(req_m.group(1).split()) if req_m else (":strips",),
        types=tuple(types_m.groups()) if types_m else (),
        directions=directions, predicates=predicates, roles=roles, allowed=_allowed(text, properties, roles))


# Body axes as quarter turns clockwise from the facing direction (seen from above, z up):
# +x is ahead, +y is to the left (counter-clockwise), -x behind, -y to the right.
_TRANSLATION_TURNS = {(1, "x"): 0, (1, "y"): -1, (-1, "x"): 2, (-1, "y"): 1}


def _atom(name: str, *args: str) -> str:
    return f"({name} {' '.join(args)})" if args else f"({name})"


def _translation(action: StatedAction, turns: int, env: Environment) -> str:
    r = env.roles
    cell_t, dir_t = (env.predicates[r["adjacency"]][0][1], env.predicates[r["adjacency"]][2][1]) \
        if len(env.predicates[r["adjacency"]]) == 3 else ("", "")
    typed = bool(env.types)
    p = (lambda v, t: f"{v} - {t}" if typed else v)
    pre = [_atom(r["position"], "?from"), _atom(r["adjacency"], "?from", "?to", "?dir")]
    params = [p("?from", cell_t), p("?to", cell_t), p("?dir", dir_t)]
    if turns % 4 == 0:
        pre.insert(1, _atom(r["heading"], "?dir"))
    else:
        params.append(p("?face", dir_t))
        pre.insert(1, _atom(r["heading"], "?face"))
        n = len(env.directions)
        pairs = [f"(and (= ?face {d}) (= ?dir {env.directions[(i + turns) % n]}))" for i, d in enumerate(env.directions)]
        pre.append(f"(or {' '.join(pairs)})")
    if len(env.allowed) == 1:
        pre.append(_atom(env.allowed[0], "?to"))
    elif env.allowed:
        pre.append(f"(or {' '.join(_atom(name, '?to') for name in env.allowed)})")
    return (f"  (:action {action.ident}\n"
            f"    :parameters ({' '.join(params)})\n"
            f"    :precondition (and {' '.join(pre)})\n"
            f"    :effect (and (not {_atom(r['position'], '?from')}) {_atom(r['position'], '?to')}))")


def _rotation(action: StatedAction, turns: int, env: Environment) -> str:
    heading, dirs, n = env.roles["heading"], env.directions, len(env.directions)
    whens = [f"      (when {_atom(heading, d)} (and {_atom(heading, dirs[(i + turns) % n])} (not {_atom(heading, d)})))"
             for i, d in enumerate(dirs)]
    return (f"  (:action {action.ident}\n"
            f"    :parameters ()\n"
            f"    :precondition (and)\n"
            f"    :effect (and\n" + "\n".join(whens) + "))")


def _action_text(action: StatedAction, env: Environment) -> str | None:
    linear = [(s, a) for s, a, k in action.motions if k == "linear" and (s, a) in _TRANSLATION_TURNS]
    angular = [s for s, a, k in action.motions if k == "angular" and a == "z"]
    if action.is_null or (not linear and not angular):
        return None
    if linear and not angular and len(linear) == 1:
        return _translation(action, _TRANSLATION_TURNS[linear[0]], env)
    if angular and not linear:
        return _rotation(action, -1 if angular[0] > 0 else 1, env)  # right-hand rule: + is counter-clockwise
    return None  # a combined motion has no single-cell meaning in this grid vocabulary


def compose_domain(request_text: str, mistake: str = "none") -> str:
    """The PDDL domain the request describes, optionally with one deliberate, realistic mistake."""
    actions, env = parse_actions(request_text), parse_environment(request_text)
    bodies = [b for b in (_action_text(a, env) for a in actions) if b]
    if not bodies:
        raise DomainPromptError("none of the listed actions moves the robot")
    requirements = list(env.requirements)
    if any("(= ?face" in b for b in bodies):
        requirements += [r for r in (":equality", ":disjunctive-preconditions") if r not in requirements]
    if any("(or (" in b for b in bodies) and ":disjunctive-preconditions" not in requirements:
        requirements.append(":disjunctive-preconditions")
    predicates = " ".join(
        _atom(name, *[f"{v} - {t}" if env.types else v for v, t in params]) for name, params in env.predicates.items())
    direction_type = f" - {env.types[1]}" if len(env.types) > 1 else ""
    text = (f"(define (domain {env.domain_name})\n"
            f"  (:requirements {' '.join(requirements)})\n"
            + (f"  (:types {' '.join(env.types)})\n" if env.types else "")
            + f"  (:constants {' '.join(env.directions)}{direction_type})\n"
            f"  (:predicates {predicates})\n" + "\n".join(bodies) + ")\n")
    return _with_mistake(text, mistake, env)


def _with_mistake(text: str, mistake: str, env: Environment) -> str:
    if mistake == "no_pddl":  # a reply that talks about the domain instead of giving it
        actions = re.findall(r"\(:action (\S+)", text)
        return f"The domain needs the actions {', '.join(actions)} over the predicates given; " \
               "each translation moves the robot to an adjacent open cell and each rotation changes its facing."
    if mistake == "paren":
        return text.rstrip()[:-1] + "\n"
    if mistake == "undeclared_predicate" and env.allowed:
        return text.replace(f"({env.allowed[0]} ?to)", "(free ?to)", 1)
    if mistake == "arity":
        return text.replace(f"({env.roles['adjacency']} ?from ?to ?dir)", f"({env.roles['adjacency']} ?from ?to)", 1)
    return text


def answer_domain_conversation(messages: list[dict], mistake: str) -> str:
    """Reply to a domain request (first turn: maybe with the mistake) or a repair request."""
    users = [m["content"] for m in messages if m.get("role") == "user"]
    request = next((u for u in users if is_domain_request(u)), None)
    if request is None:
        raise DomainPromptError("a repair request without the original domain request in the conversation")
    first_turn = not any(m.get("role") == "assistant" for m in messages)
    domain = compose_domain(request, mistake if first_turn else "none")
    if "(define" not in domain:
        return domain
    return f"Here is the PDDL domain.\n\n```pddl\n{domain}```\n"


class DomainSkill:
    """Writes the PDDL domain a domain prompt describes, and answers its repair requests.

    The domain is composed from the stated symbols and predicates only; the repair answer
    recomposes it from the original request in the conversation.
    """

    name = "pddl_domain"

    def __init__(self, settings: OfflineSettings) -> None:
        self.mistake = settings.domain_mistake

    def matches(self, prompt_text: str) -> bool:
        return is_domain_request(prompt_text) or is_repair_request(prompt_text)

    def answer(self, prompt_text: str, rng: np.random.Generator, conversation: list[dict]) -> str:
        return answer_domain_conversation(plain_conversation(conversation), self.mistake)
