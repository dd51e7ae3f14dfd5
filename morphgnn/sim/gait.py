"""Gaits (which feet swing when) and command plans (what the robot is asked to do when).

A :class:`Gait` gives each foot a phase offset in ``[0, 1)`` of a cycle of ``period`` seconds;
a foot is in stance for the first ``duty`` of its cycle and swings for the rest. Offsets are
given by leg name (``FR``, ``FL``, ``RR``, ``RL``, also ``LF``-style and ``left``/``right``) and
matched to the robot's feet by name, so the order of the feet never matters.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import DataError

__all__ = [
    "Gait",
    "GAITS",
    "get_gait",
    "leg_key",
    "Plan",
    "get_plan",
    "PLANS",
    "Resumable",
    "Command",
]


@dataclass(frozen=True)
class Gait:
    """A periodic contact schedule.

    Args:
        name (str): the gait's name.
        offsets (dict[str, float]): leg key (``FR``, ``FL``, ``RR``, ``RL``, ``L``, ``R``) ->
            phase offset in ``[0, 1)``.
        duty (float): stance fraction of a cycle.
        period (float): cycle time at the reference leg length of 0.4 m, s (scaled with the
            square root of the robot's leg length).
        swing_height (float): apex of a swing above the straight line, as a fraction of the
            leg length.
    """

    name: str
    offsets: dict[str, float]
    duty: float
    period: float
    swing_height: float = 0.2

    def offsets_for(self, feet: Sequence[str]) -> np.ndarray:
        """Phase offsets of ``feet`` (leg or foot names), matched by leg key."""
        out = []
        for foot in feet:
            key = leg_key(foot)
            if key not in self.offsets:
                raise DataError(
                    f"gait '{self.name}': foot '{foot}' matches no leg of the gait "
                    f"({', '.join(self.offsets)}); name feet FR/FL/RR/RL or left/right"
                )
            out.append(self.offsets[key])
        return np.asarray(out, dtype=float)

    def support_fraction(self, feet: Sequence[str]) -> float:
        """Fraction of a cycle in which at least one foot is in stance."""
        off = self.offsets_for(feet)
        phase = np.linspace(0.0, 1.0, 1000, endpoint=False)
        stance = ((phase[:, None] - off[None, :]) % 1.0) < self.duty
        return float(stance.any(axis=1).mean())


_PATTERNS = (
    (re.compile(r"(^|[^a-z])(fr|rf)([^a-z]|$)"), "FR"),
    (re.compile(r"(^|[^a-z])(fl|lf)([^a-z]|$)"), "FL"),
    (re.compile(r"(^|[^a-z])(rr|hr|rh)([^a-z]|$)"), "RR"),
    (re.compile(r"(^|[^a-z])(rl|hl|lh)([^a-z]|$)"), "RL"),
    (re.compile(r"(^|[^a-z])(left|l)([^a-z]|$)"), "L"),
    (re.compile(r"(^|[^a-z])(right|r)([^a-z]|$)"), "R"),
)


def leg_key(link: str) -> str:
    """``FR``/``FL``/``RR``/``RL`` for a quadruped foot, ``L``/``R`` for a biped foot, or ``""``."""
    text = link.lower()
    for pattern, key in _PATTERNS:
        if pattern.search(text):
            return key
    return ""


GAITS: dict[str, Gait] = {
    g.name: g
    for g in (
        Gait("stand", {"FR": 0, "FL": 0, "RR": 0, "RL": 0, "L": 0, "R": 0}, 1.0, 1.0),
        Gait("trot", {"FR": 0.0, "FL": 0.5, "RR": 0.5, "RL": 0.0}, 0.5, 0.33),
        Gait("walk", {"FR": 0.0, "RL": 0.25, "FL": 0.5, "RR": 0.75}, 0.75, 0.6, 0.15),
        Gait("bound", {"FR": 0.0, "FL": 0.0, "RR": 0.5, "RL": 0.5}, 0.45, 0.3),
        Gait("pace", {"FR": 0.0, "RR": 0.0, "FL": 0.5, "RL": 0.5}, 0.5, 0.3),
        Gait("gallop", {"FR": 0.0, "FL": 0.1, "RR": 0.5, "RL": 0.6}, 0.4, 0.32),
        Gait("pronk", {"FR": 0.0, "FL": 0.0, "RR": 0.0, "RL": 0.0}, 0.6, 0.3, 0.15),
        Gait("biped_step", {"L": 0.0, "R": 0.5}, 0.8, 3.0, 0.1),
    )
}


def get_gait(name: str | Gait) -> Gait:
    """The gait called ``name``.

    Raises:
        DataError: the name is unknown.
    """
    if isinstance(name, Gait):
        return name
    if name not in GAITS:
        raise DataError(f"gait '{name}' is not known; known gaits: {', '.join(GAITS)}")
    return GAITS[name]


@dataclass(frozen=True)
class Command:
    """What the controller is asked to do at one instant (body heading frame)."""

    vx: float
    vy: float
    yaw_rate: float
    step: bool


@dataclass(frozen=True)
class Plan:
    """A timeline of commands: ``stand`` seconds standing, a ``ramp`` up to ``speed`` and then
    the path ``path``: ``straight``, ``figure8`` (alternating circles of ``radius``),
    ``circle_left`` / ``circle_right`` or ``mixed`` (figure-8 30 s, forward 5 s, backward 5 s,
    turn left 5 s, turn right 5 s, stand 5 s, repeated: the A1 dataset's plan).
    """

    speed: float
    path: str = "straight"
    radius: float = 2.5
    stand: float = 0.5
    ramp: float = 1.0

    def __call__(self, t: float) -> Command:
        if t < self.stand:
            return Command(0.0, 0.0, 0.0, False)
        t = t - self.stand
        v = self.speed * min(1.0, t / self.ramp) if self.ramp > 0 else self.speed
        w = self.speed / self.radius if self.radius > 0 else 0.0
        if self.path == "straight":
            return Command(v, 0.0, 0.0, True)
        if self.path == "circle_left":
            return Command(v, 0.0, w * v / max(self.speed, 1e-9), True)
        if self.path == "circle_right":
            return Command(v, 0.0, -w * v / max(self.speed, 1e-9), True)
        if self.path == "figure8":
            return Command(v, 0.0, self._eight(t, v, w), True)
        if self.path == "mixed":
            return self._mixed(t, v, w)
        raise DataError(f"path '{self.path}' is not known; known paths: {', '.join(PLANS)}")

    def _eight(self, t: float, v: float, w: float) -> float:
        lap = 2 * math.pi / w if w > 0 else math.inf
        sign = 1.0 if (t // lap) % 2 == 0 else -1.0
        return sign * w * v / max(self.speed, 1e-9)

    def _mixed(self, t: float, v: float, w: float) -> Command:
        cycle = t % 55.0
        if cycle < 30.0:
            return Command(v, 0.0, self._eight(cycle, v, w), True)
        if cycle < 35.0:
            return Command(self.speed, 0.0, 0.0, True)
        if cycle < 40.0:
            return Command(-0.5 * self.speed, 0.0, 0.0, True)
        if cycle < 45.0:
            return Command(0.0, 0.0, 0.6, True)
        if cycle < 50.0:
            return Command(0.0, 0.0, -0.6, True)
        return Command(0.0, 0.0, 0.0, False)


class Resumable:
    """A plan whose commands ramp up again from zero after :meth:`restart` (after a fall).

    Args:
        plan (Plan): the plan followed.
        ramp (float, optional): seconds of the ramp (default: ``1.0``).
    """

    def __init__(self, plan: Plan, ramp: float = 1.0) -> None:
        self.plan = plan
        self.resume_ramp = ramp
        self.t0: float | None = None

    def restart(self, t: float) -> None:
        """Ramp the commands up from zero starting at time ``t``."""
        self.t0 = t

    def __call__(self, t: float) -> Command:
        c = self.plan(t)
        if self.t0 is None or t >= self.t0 + self.resume_ramp:
            return c
        k = max(0.0, (t - self.t0) / self.resume_ramp)
        return Command(c.vx * k, c.vy * k, c.yaw_rate * k, c.step and k > 0)

    def __getattr__(self, name: str):
        return getattr(self.plan, name)


PLANS = ("straight", "figure8", "circle_left", "circle_right", "mixed")


def get_plan(path: str, speed: float, **kwargs: float) -> Plan:
    """The plan ``path`` at ``speed`` m/s.

    Raises:
        DataError: the path is unknown.
    """
    if path not in PLANS:
        raise DataError(f"path '{path}' is not known; known paths: {', '.join(PLANS)}")
    return Plan(speed=float(speed), path=path, **kwargs)
