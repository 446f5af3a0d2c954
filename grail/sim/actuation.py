"""The initial actuation sequence: which action the robot is commanded to do, and for how long.

The paper drives the robot around an empty room "such that it was always either moving forward,
turning right, turning left, or standing still". An :class:`ActuationSequence` states that as data:
a list of timed segments, each naming an action, and for each action the body twist it commands.
A segment may scale its action's twist (``scale``, default 1): a real robot explores at varied
speeds, and the clustering has to group the action types, not the particular speeds.
The action names reach the table only as the evaluation column, never the method.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping, Sequence
from typing import Any

from grail.errors import ConfigError

TWIST_KEYS: tuple[str, ...] = ("u", "v", "wz")
"""Body twist components a command may set: forward and lateral speed (m/s), yaw rate (rad/s)."""

_EPS_S = 1e-9  # tolerance when a sample time falls on a segment boundary


def _plain(value: Any) -> Any:
    """Turn an OmegaConf ListConfig/DictConfig into plain Python; leave anything else as it is."""
    try:
        from omegaconf import DictConfig, ListConfig, OmegaConf
    except ImportError:  # omegaconf is a dependency, but this module needs nothing else from it
        return value
    if isinstance(value, (DictConfig, ListConfig)):
        return OmegaConf.to_container(value, resolve=True)
    return value


def _number(value: Any, where: str) -> float:
    """A finite float, or a ConfigError naming ``where``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{where}={value!r}: expected a finite number")
    return float(value)


class ActuationSequence:
    """Timed segments of named actions plus the body twist each action commands.

    Validated on construction so a typo in the YAML fails before any simulation starts.
    """

    def __init__(self, segments: Sequence[Mapping[str, Any]], commands: Mapping[str, Mapping[str, float]]) -> None:
        segments = _plain(segments)
        commands = _plain(commands)
        self.commands: dict[str, dict[str, float]] = self._check_commands(commands)
        self.segments: list[dict[str, Any]] = self._check_segments(segments, self.commands)
        ends: list[float] = []
        total = 0.0
        for segment in self.segments:
            total += segment["duration_s"]
            ends.append(total)
        self._ends = ends

    @staticmethod
    def _check_commands(commands: Any) -> dict[str, dict[str, float]]:
        if not isinstance(commands, Mapping) or not commands:
            raise ConfigError(f"actuation.commands={commands!r}: expected a non-empty mapping action -> twist {{u, v, wz}}")
        checked: dict[str, dict[str, float]] = {}
        for name, twist in commands.items():
            if not isinstance(name, str) or not name:
                raise ConfigError(f"actuation.commands key {name!r}: expected a non-empty action name")
            twist = {} if twist is None else twist
            if not isinstance(twist, Mapping):
                raise ConfigError(f"actuation.commands.{name}={twist!r}: expected a mapping with keys among {', '.join(TWIST_KEYS)}")
            unknown = [k for k in twist if k not in TWIST_KEYS]
            if unknown:
                raise ConfigError(f"actuation.commands.{name}.{unknown[0]}: unknown twist key; valid keys are {', '.join(TWIST_KEYS)}")
            checked[name] = {k: _number(twist.get(k, 0.0), f"actuation.commands.{name}.{k}") for k in TWIST_KEYS}
        return checked

    @staticmethod
    def _check_segments(segments: Any, commands: dict[str, dict[str, float]]) -> list[dict[str, Any]]:
        if isinstance(segments, (str, bytes)) or not isinstance(segments, Sequence) or not segments:
            raise ConfigError(f"actuation.segments={segments!r}: expected a non-empty list of {{action, duration_s}}")
        valid = ", ".join(sorted(commands))
        checked: list[dict[str, Any]] = []
        for i, segment in enumerate(segments):
            where = f"actuation.segments[{i}]"
            if not isinstance(segment, Mapping):
                raise ConfigError(f"{where}={segment!r}: expected a mapping with keys action, duration_s")
            extra = [k for k in segment if k not in ("action", "duration_s", "scale")]
            if extra or "action" not in segment or "duration_s" not in segment:
                raise ConfigError(f"{where}={dict(segment)!r}: expected the keys action, duration_s (and optionally scale)")
            action = segment["action"]
            if action not in commands:
                raise ConfigError(f"{where}.action={action!r}: not in commands ({valid})")
            duration = _number(segment["duration_s"], f"{where}.duration_s")
            if duration <= 0:
                raise ConfigError(f"{where}.duration_s={segment['duration_s']!r}: must be > 0")
            scale = _number(segment.get("scale", 1.0), f"{where}.scale")
            if scale <= 0:
                raise ConfigError(f"{where}.scale={segment['scale']!r}: must be > 0")
            checked.append({"action": action, "duration_s": duration, "scale": scale})
        return checked

    @property
    def total_duration_s(self) -> float:
        """Length of the whole sequence (s): sets how many samples the simulator records."""
        return self._ends[-1]

    def command_at(self, t: float) -> tuple[str, dict[str, float]]:
        """The action commanded at time ``t`` (s) and its twist; a boundary belongs to the next segment."""
        if not 0.0 <= t < self.total_duration_s + _EPS_S:
            raise ValueError(f"t={t!r}: outside the sequence [0, {self.total_duration_s})")
        segment = self.segments[min(bisect.bisect_right(self._ends, t + _EPS_S), len(self.segments) - 1)]
        action = segment["action"]
        return action, {k: v * segment["scale"] for k, v in self.commands[action].items()}

    def time_per_action(self) -> dict[str, float]:
        """Seconds spent on each action: to check the mix of the sequence (e.g. 40 % forward)."""
        totals = {name: 0.0 for name in self.commands}
        for segment in self.segments:
            totals[segment["action"]] += segment["duration_s"]
        return totals

    def __len__(self) -> int:
        return len(self.segments)

    def __repr__(self) -> str:
        return f"ActuationSequence({len(self.segments)} segments, {self.total_duration_s:g} s, actions {sorted(self.commands)})"
