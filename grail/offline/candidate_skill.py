"""Offline responder skill for the action-symbol candidate prompt (the paper's Fig. 4A; NOT a language model).

It reads the velocities written in the prompt (sign and size of each body-axis channel, the
right-hand rule for rotations), names the motion they describe, and draws, seeded by the
prompt text, a phrase from a vocabulary of synonyms for that motion; with probability
``wrong_rate`` it answers a plausible wrong phrase instead, the noise clustering and VSMA remove.
A prompt with several ``Row <n>, Time <t>:`` blocks that asks for one line per row gets one
``Row <n>: <phrase>`` line per block, each read from that block's velocities alone.
"""

from __future__ import annotations

import re

import numpy as np

from grail.offline.settings import OfflineSettings
from grail.trajectory import CHANNELS

LINEAR_THRESHOLD = 0.05  # m/s: slower than this counts as not moving along that axis
ANGULAR_THRESHOLD = 0.05  # rad/s
SIDE_SHARE = 0.2  # a velocity under this share of the largest of its kind (linear, angular) is drift, not a motion
QUARTER_TURN_REACH = 0.3  # m: travelling less than this while turning a quarter is turning on the spot
STYLE_NOISE_RATE = 0.15  # share of replies with surface noise (capitals, quotes, a full stop), like real LLM output

_NUMBER = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
_UNIT = r"(?:\s*(m/s|cm/s|mm/s|rad/s|deg/s|°/s|[^\s,;]+/s))?"
# One pattern per channel, built from the channel descriptions the prompts are written with.
_CHANNEL_PATTERNS: dict[str, re.Pattern[str]] = {
    name: re.compile(re.escape(channel.description) + r"\s*[:=]\s*(" + _NUMBER + r")" + _UNIT, re.IGNORECASE)
    for name, channel in CHANNELS.items()
}
_ROW_BLOCK = re.compile(r"^Row (\d+), Time [^:\n]*:", re.MULTILINE)  # a several-row prompt's block header
_ANY_LINE = re.compile(r"^\s*\d+\)\s*([^:=\n]+?)\s*[:=]\s*" + _NUMBER, re.MULTILINE)
# A unit the prompt writes after a value -> the factor to the channel's SI unit (m/s, rad/s).
UNITS = {"m/s": 1.0, "cm/s": 0.01, "mm/s": 0.001, "rad/s": 1.0, "deg/s": 3.141592653589793 / 180,
         "°/s": 3.141592653589793 / 180}


class CandidatePromptError(ValueError):
    """The prompt says something the responder cannot honour (a unit, a frame, a channel): it refuses."""

# Synonyms per motion with weights: the first, most natural phrase is the clear favourite.
VOCABULARY: dict[str, tuple[tuple[str, float], ...]] = {
    "still": (("stand still", 6), ("stop", 1.5), ("stationary", 1.2), ("idle", 1), ("remain stationary", 1), ("no movement", 0.8)),
    "forward": (("move forward", 6), ("go forward", 1.5), ("drive forward", 1.5), ("forward", 1), ("move straight", 1), ("advance", 0.8)),
    "backward": (("move backward", 6), ("reverse", 2), ("back up", 1.5), ("drive backward", 1), ("go backward", 1)),
    "turn_left": (("turn left", 6), ("rotate left", 1.5), ("rotate counterclockwise", 1.2), ("spin left", 1), ("turning left", 1), ("pivot left", 1)),
    "turn_right": (("turn right", 6), ("rotate right", 1.5), ("rotate clockwise", 1.2), ("spin right", 1), ("turning right", 1), ("pivot right", 1)),
    "strafe_left": (("strafe left", 6), ("slide left", 2), ("move left", 1.5), ("sidestep left", 1), ("shift left", 1)),
    "strafe_right": (("strafe right", 6), ("slide right", 2), ("move right", 1.5), ("sidestep right", 1), ("shift right", 1)),
    "arc_forward_left": (("veer left", 5), ("curve left", 2), ("arc left", 1.5), ("forward left", 1)),
    "arc_forward_right": (("veer right", 5), ("curve right", 2), ("arc right", 1.5), ("forward right", 1)),
    "arc_backward_left": (("reverse left", 5), ("back up left", 1.5), ("reverse turning left", 1)),
    "arc_backward_right": (("reverse right", 5), ("back up right", 1.5), ("reverse turning right", 1)),
    "diagonal": (("move diagonally", 5), ("diagonal motion", 1.5), ("drift diagonally", 1)),
    "ascend": (("move up", 5), ("ascend", 2), ("rise", 1.5), ("go up", 1)),
    "descend": (("move down", 5), ("descend", 2), ("sink", 1), ("go down", 1)),
    "roll_left": (("roll left", 5), ("tilt left", 2), ("bank left", 1)),
    "roll_right": (("roll right", 5), ("tilt right", 2), ("bank right", 1)),
    "pitch_up": (("pitch up", 5), ("tilt backward", 2), ("nose up", 1)),
    "pitch_down": (("pitch down", 5), ("tilt forward", 2), ("nose down", 1)),
    "complex": (("complex maneuver", 4), ("move and turn", 2), ("maneuver", 2), ("combined motion", 1)),
}

# Plausible mistakes per motion (motion -> (wrong motion, weight)): mostly the opposite direction,
# sometimes a neighbouring motion (a slow turn read as moving forward, a crawl read as stopped).
CONFUSIONS: dict[str, tuple[tuple[str, float], ...]] = {
    "still": (("forward", 2), ("turn_left", 1), ("turn_right", 1)),
    "forward": (("still", 2), ("backward", 1), ("turn_left", 1), ("turn_right", 1)),
    "backward": (("forward", 3), ("still", 1)),
    "turn_left": (("turn_right", 4), ("forward", 2), ("still", 1)),
    "turn_right": (("turn_left", 4), ("forward", 2), ("still", 1)),
    "strafe_left": (("strafe_right", 3), ("turn_left", 2), ("forward", 1)),
    "strafe_right": (("strafe_left", 3), ("turn_right", 2), ("forward", 1)),
    "arc_forward_left": (("arc_forward_right", 3), ("turn_right", 1), ("backward", 1)),
    "arc_forward_right": (("arc_forward_left", 3), ("turn_left", 1), ("backward", 1)),
    "arc_backward_left": (("arc_backward_right", 3), ("forward", 1)),
    "arc_backward_right": (("arc_backward_left", 3), ("forward", 1)),
    "ascend": (("descend", 3), ("still", 1)),
    "descend": (("ascend", 3), ("still", 1)),
    "roll_left": (("roll_right", 3), ("turn_left", 1)),
    "roll_right": (("roll_left", 3), ("turn_right", 1)),
    "pitch_up": (("pitch_down", 3), ("still", 1)),
    "pitch_down": (("pitch_up", 3), ("still", 1)),
    "diagonal": (("turn_left", 1), ("turn_right", 1), ("still", 1)),
    "complex": (("forward", 1), ("still", 1)),
}


def parse_channels(prompt_text: str, frame_text: str | None = None) -> dict[str, float]:
    """The channel readings written in the prompt, by channel name ("u", "wz", ...), in SI units.

    ``frame_text`` states the frame when ``prompt_text`` is one block of a longer prompt.

    Refused (:class:`CandidatePromptError`): a unit it does not know, a channel line in other
    words than the body-axis descriptions, a frame other than a right-handed one with z up. A
    left-handed frame with z up (x ahead) has y to the right and rotations of the other sense:
    those readings are turned into the right-handed frame.
    """
    known = {c.description.lower() for c in CHANNELS.values()}
    for wording in _ANY_LINE.findall(prompt_text):
        if wording.strip().lower() not in known:
            raise CandidatePromptError(f"the prompt names a channel {wording.strip()!r}, which I cannot read "
                                       f"(I read: {', '.join(sorted(known))})")
    readings: dict[str, float] = {}
    for name, pattern in _CHANNEL_PATTERNS.items():
        found = pattern.search(prompt_text)
        if found is not None:
            unit = found.group(2)
            if unit and unit.lower() not in UNITS:
                raise CandidatePromptError(f"the prompt gives {CHANNELS[name].description} in {unit!r}, a unit I "
                                           f"cannot read (known: {', '.join(UNITS)})")
            if unit and (unit.lower() in ("rad/s", "deg/s", "°/s")) != (CHANNELS[name].kind == "angular"):
                raise CandidatePromptError(f"the prompt gives {CHANNELS[name].description} in {unit!r}, which is not "
                                           "a unit of that kind of velocity")
            readings[name] = float(found.group(1)) * (UNITS[unit.lower()] if unit else 1.0)
    return _in_right_handed_frame(prompt_text if frame_text is None else frame_text, readings)


def _in_right_handed_frame(prompt_text: str, readings: dict[str, float]) -> dict[str, float]:
    lowered = prompt_text.lower()
    frame = re.search(r"\b(\w+)-handed\b", lowered)
    if frame is None or frame.group(1) == "right":
        return readings
    if frame.group(1) != "left" or "up-pointing z" not in lowered:
        raise CandidatePromptError(f"the prompt states a {frame.group(1)}-handed frame"
                                   + ("" if frame.group(1) != "left" else " without saying where z points")
                                   + ", which I cannot read")
    flipped = {"v", "wx", "wy", "wz"}  # y points right; every rotation has the other sense
    return {name: -value if name in flipped else value for name, value in readings.items()}


def _moving(readings: dict[str, float]) -> dict[str, float]:
    """The readings that are a motion, judged by size relative to the others as much as absolutely.

    A velocity counts when it exceeds its absolute threshold and ``SIDE_SHARE`` of the largest
    velocity of its kind: 0.1 m/s of lateral drift at 9 m/s, or a road's climb, is no sideways or
    vertical motion. A forward speed that covers under ``QUARTER_TURN_REACH`` during a quarter
    turn at the measured yaw rate is a turn on the spot, not an arc.
    """
    def kind(name: str) -> str:
        return CHANNELS[name].kind

    largest = {k: max((abs(v) for n, v in readings.items() if kind(n) == k), default=0.0)
               for k in ("linear", "angular")}
    moving = {name: value for name, value in readings.items()
              if abs(value) > max(LINEAR_THRESHOLD if kind(name) == "linear" else ANGULAR_THRESHOLD,
                                  SIDE_SHARE * largest[kind(name)])}
    turn = abs(moving.get("wz", 0.0))
    if turn and "u" in moving and abs(moving["u"]) * (np.pi / 2) / turn < QUARTER_TURN_REACH:
        del moving["u"]
    return moving


def classify_motion(readings: dict[str, float]) -> str:
    """The motion the readings describe (a key of :data:`VOCABULARY`).

    Body frame: x forward, y left, z up (right-handed). Positive rotation follows the right-hand
    rule, so wz > 0 turns left (counter-clockwise seen from above), wx > 0 rolls right (the right
    side dips), wy > 0 pitches the nose down.
    """
    moving = _moving(readings)
    if not moving:
        return "still"
    planar = {k: v for k, v in moving.items() if k in ("u", "v", "wz")}
    spatial = {k: v for k, v in moving.items() if k in ("w", "wx", "wy")}
    if spatial:
        if planar or len(spatial) > 1:
            return "complex"
        (name, value), = spatial.items()
        return {
            "w": ("ascend", "descend"),
            "wx": ("roll_right", "roll_left"),
            "wy": ("pitch_down", "pitch_up"),
        }[name][0 if value > 0 else 1]
    names = set(planar)
    if names == {"u"}:
        return "forward" if planar["u"] > 0 else "backward"
    if names == {"v"}:
        return "strafe_left" if planar["v"] > 0 else "strafe_right"
    if names == {"wz"}:
        return "turn_left" if planar["wz"] > 0 else "turn_right"
    if names == {"u", "wz"}:
        direction = "forward" if planar["u"] > 0 else "backward"
        side = "left" if planar["wz"] > 0 else "right"
        return f"arc_{direction}_{side}"
    if names == {"u", "v"}:
        return "diagonal"
    return "complex"


def _weighted_choice(options: tuple[tuple[str, float], ...], rng: np.random.Generator) -> str:
    """One option, drawn with probability proportional to its weight (one uniform draw)."""
    target = rng.random() * sum(w for _, w in options)
    for phrase, weight in options:
        target -= weight
        if target < 0:
            return phrase
    return options[-1][0]


def _style(phrase: str, rng: np.random.Generator) -> str:
    """Occasional surface noise real models produce (the paper's Fig. 4B shows quoted replies)."""
    if rng.random() >= STYLE_NOISE_RATE:
        return phrase
    form = int(rng.integers(4))
    if form == 0:
        return phrase[:1].upper() + phrase[1:]
    if form == 1:
        return phrase + "."
    if form == 2:
        return f'"{phrase}"'
    return phrase.title()


class CandidateSkill:
    """Names the motion in a candidate prompt: "Row r, Time t: Given: 1) x body axis linear velocity: ..."."""

    name = "candidate"

    def __init__(self, settings: OfflineSettings) -> None:
        self.wrong_rate = float(settings.wrong_rate)

    def matches(self, prompt_text: str) -> bool:
        lowered = prompt_text.lower()
        if "phrase" not in lowered or "action of the robot" not in lowered:
            return False
        return any(pattern.search(prompt_text) for pattern in _CHANNEL_PATTERNS.values()) or \
            bool(_ANY_LINE.search(prompt_text))

    def answer(self, prompt_text: str, rng: np.random.Generator, conversation: list[dict]) -> str:
        starts = list(_ROW_BLOCK.finditer(prompt_text))
        if not starts or "one line per row" not in prompt_text.lower():
            return self._phrase(parse_channels(prompt_text), rng)
        ends = [m.start() for m in starts[1:]] + [len(prompt_text)]
        return "\n".join(f"Row {m.group(1)}: {self._phrase(parse_channels(prompt_text[m.start():end], prompt_text), rng)}"
                         for m, end in zip(starts, ends))

    def _phrase(self, readings: dict[str, float], rng: np.random.Generator) -> str:
        motion = classify_motion(readings)
        if rng.random() < self.wrong_rate:
            motion = _weighted_choice(CONFUSIONS[motion], rng)
        return _style(_weighted_choice(VOCABULARY[motion], rng), rng)
