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

A combined motion (forward while turning, an arc) is composed from its numbers: the speeds the
meaning states (m/s, rad/s or deg/s; another unit is refused) held for the primitive's duration
give the displacement and the turn; at the cell size the prompt states, an arc that ends in its
own cell is a change of facing, one that ends in the cell ahead is a move plus a change of
facing, a quarter arc that ends in the cell ahead and aside (a lattice one turning radius wide) is a
move through the cell ahead into its side neighbour plus the quarter turn, anything else is left out with a "Left out: <name>: <reason>" line. A prompt stating a
left-handed frame reverses the sense of a rotation; one stating another frame is refused.

A settings switch (``domain_mistake``) makes the FIRST answer of a conversation contain one
realistic mistake. A repair request is answered by :mod:`grail.offline.domain_repair` from the
conversation alone (the earlier reply and the feedback): it never learns what was planted.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass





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
    speeds: tuple[float | None, ...] = ()  # per motion: its stated speed in SI units (m/s, rad/s), if stated
    duration_s: float | None = None  # the motor primitive's duration
    cell_m: float | None = None  # the cell size the prompt states ("one cell (1 m)")
    handedness: int = 1  # +1: right-handed frame (positive z is counter-clockwise), -1: left-handed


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


_SPEED = re.compile(r"(positive|negative) (x|y|z) body axis (linear|angular) velocity, about ([\d.]+) ([^\s,;()]+)")
_UNITS = {"m/s": 1.0, "cm/s": 0.01, "mm/s": 0.001, "rad/s": 1.0, "deg/s": math.pi / 180, "°/s": math.pi / 180}
_DURATION = re.compile(r"Motor primitive:[^\n]*? for ([\d.]+) s")
_CELL = re.compile(r"one cell \(([\d.]+) m\)")


def handedness(text: str) -> int:
    """+1 for a right-handed frame (or none stated), -1 for a left-handed one; another frame is refused."""
    lowered = text.lower()
    if "left-handed" in lowered or "left handed" in lowered:
        return -1
    other = re.search(r"\b(\w+)-handed\b", lowered)
    if other and other.group(1) != "right":
        raise DomainPromptError(f"the prompt states a {other.group(1)}-handed frame, which I cannot read")
    return 1


def parse_actions(text: str) -> list[StatedAction]:
    """The actions the prompt lists, with their motions read from the stated meaning (units converted)."""
    actions, frame = [], handedness(text)
    cell = _CELL.search(text)
    for m in _ACTION_LINE.finditer(text):
        meaning = m.group("rest").split("Motor primitive:")[0]
        motions = tuple((1 if s == "positive" else -1, axis, kind) for s, axis, kind in _MOTION.findall(meaning))
        speeds = []
        for _, _, _, value, unit in _SPEED.findall(meaning):
            if unit not in _UNITS:
                raise DomainPromptError(f"the meaning of {m.group('name')!r} gives a speed in {unit!r}, a unit I "
                                        f"cannot read (known: {', '.join(_UNITS)})")
            speeds.append(float(value) * _UNITS[unit])
        duration = _DURATION.search(m.group("rest"))
        actions.append(StatedAction(m.group("name"), m.group("ident"), motions,
                                    "null action" in m.group("rest") or not motions,
                                    tuple(speeds) if len(speeds) == len(motions) else (),
                                    float(duration.group(1)) if duration else None,
                                    float(cell.group(1)) if cell else None, frame))
    if not actions:
        raise DomainPromptError("no actions listed in the domain prompt")
    return actions


def role_of(meaning: str) -> str | None:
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
        role = role_of(m.group("meaning"))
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


def _arc(action: StatedAction, env: Environment) -> str | None:
    """Forward (or backward) while turning about z: where the stated speeds, held for the step, end."""
    by_kind = {(a, k): (sign * speed) for (sign, a, k), speed in zip(action.motions, action.speeds)}
    u, wz = by_kind.get(("x", "linear")), by_kind.get(("z", "angular"))
    if u is None or wz is None or len(by_kind) != 2 or not action.duration_s or not action.cell_m or wz == 0:
        return None
    angle = wz * action.handedness * action.duration_s  # counter-clockwise, seen from above
    ahead, left = u / wz * math.sin(wz * action.duration_s), u / wz * (1 - math.cos(wz * action.duration_s))
    quarter = round(angle / (math.pi / 2))
    cells = (round(ahead / action.cell_m), round(left * action.handedness / action.cell_m))
    if quarter == 0 or abs(angle - quarter * math.pi / 2) > math.pi / 8:
        return None
    if cells == (0, 0):
        return _rotation(action, -quarter, env)
    if cells in ((1, 0), (-1, 0)):
        move = _translation(action, 0 if cells[0] > 0 else 2, env)
        heading, dirs, n = env.roles["heading"], env.directions, len(env.directions)
        whens = " ".join(f"(when {_atom(heading, d)} (and {_atom(heading, dirs[(i - quarter) % n])} "
                         f"(not {_atom(heading, d)})))" for i, d in enumerate(dirs))
        return move[:-2] + f" {whens}))"
    near = max(abs(abs(ahead) / action.cell_m - 1), abs(abs(left) / action.cell_m - 1)) <= 0.25  # by that cell's centre
    if abs(cells[0]) == 1 and abs(cells[1]) == 1 and abs(quarter) == 1 and near:
        return _diagonal_arc(action, cells, quarter, env)
    return None


def _diagonal_arc(action: StatedAction, cells: tuple[int, int], quarter: int, env: Environment) -> str:
    """An arc that ends in the cell ahead-and-aside (a quarter arc one cell wide): through the cell ahead
    (behind, when it backs) into its neighbour on the side the arc bends to, facing a quarter turn away.
    As few parameters as the motion needs: driving forward, the cell ahead lies along the facing and the
    side is the new heading (a validator that enumerates groundings pays for every parameter)."""
    r, dirs, n = env.roles, env.directions, len(env.directions)
    adjacency = env.predicates[r["adjacency"]]
    cell_t, dir_t = (adjacency[0][1], adjacency[2][1]) if len(adjacency) == 3 else ("", "")
    p = (lambda v, t: f"{v} - {t}" if env.types else v)
    aside = -1 if cells[1] > 0 else 1  # to the left is a quarter turn counter-clockwise
    if cells[0] > 0 and aside == -quarter:
        through, side = "?face", "?new"
        ways = [f"(and (= ?face {d}) (= ?new {dirs[(i - quarter) % n]}))" for i, d in enumerate(dirs)]
    else:  # backing: the cell behind, the side and the new heading are three directions of their own
        through, side = "?dir", "?side"
        ways = [f"(and (= ?face {d}) (= ?dir {dirs[(i + 2) % n]}) (= ?side {dirs[(i + aside) % n]}) "
                f"(= ?new {dirs[(i - quarter) % n]}))" for i, d in enumerate(dirs)]
    directions = sorted({"?face", through, side, "?new"}, key=("?face", "?dir", "?side", "?new").index)
    allowed = [f"(or {' '.join(_atom(name, cell) for name in env.allowed)})" if len(env.allowed) > 1
               else _atom(env.allowed[0], cell) for cell in ("?via", "?to")] if env.allowed else []
    pre = [_atom(r["position"], "?from"), _atom(r["heading"], "?face"), _atom(r["adjacency"], "?from", "?via", through),
           _atom(r["adjacency"], "?via", "?to", side), f"(or {' '.join(ways)})", *allowed]
    params = [p(v, cell_t) for v in ("?from", "?via", "?to")] + [p(v, dir_t) for v in directions]
    return (f"  (:action {action.ident}\n"
            f"    :parameters ({' '.join(params)})\n"
            f"    :precondition (and {' '.join(pre)})\n"
            f"    :effect (and (not {_atom(r['position'], '?from')}) {_atom(r['position'], '?to')} "
            f"(not {_atom(r['heading'], '?face')}) {_atom(r['heading'], '?new')}))")


def why_left_out(action: StatedAction) -> str:
    """Why :func:`action_text` writes no action for a moving action (for its "Left out:" line)."""
    if not action.speeds or not action.duration_s or not action.cell_m:
        return "its speeds, its duration or the cell size are not stated, so I cannot tell where it ends"
    return ("it ends neither in its own cell nor in the cell ahead at a grid heading (nor a quarter turn away in the "
            "cell ahead and aside), which no action of this maze vocabulary can say")


def action_text(action: StatedAction, env: Environment) -> str | None:
    """The PDDL action for one stated action, or None (null action, or a motion the grid cannot say)."""
    linear = [(s, a) for s, a, k in action.motions if k == "linear" and (s, a) in _TRANSLATION_TURNS]
    angular = [s for s, a, k in action.motions if k == "angular" and a == "z"]
    if action.is_null or (not linear and not angular):
        return None
    if linear and not angular and len(linear) == 1:
        return _translation(action, _TRANSLATION_TURNS[linear[0]], env)
    if angular and not linear:  # right-hand rule: + is counter-clockwise (reversed in a left-handed frame)
        return _rotation(action, -1 if angular[0] * action.handedness > 0 else 1, env)
    return _arc(action, env)


def compose_domain(request_text: str, mistake: str = "none") -> str:
    """The PDDL domain the request describes, optionally with one deliberate, realistic mistake."""
    actions, env = parse_actions(request_text), parse_environment(request_text)
    bodies = [b for b in (action_text(a, env) for a in actions) if b]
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


def left_out_lines(request_text: str) -> str:
    """A "Left out: <name>: <reason>" line per moving action the domain cannot say."""
    env = parse_environment(request_text)
    return "".join(f"Left out: {a.ident}: {why_left_out(a)}.\n" for a in parse_actions(request_text)
                   if not a.is_null and action_text(a, env) is None)
