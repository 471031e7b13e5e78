"""The simulated gaze user: where the eye points, sample by sample, as an eye tracker reports it.

No ROS, no simulator: directions are unit vectors in the eye's frame (the scene camera's optical
frame: x right, y down, z forward), and the caller says what the user looks at as a few *points
of interest* in that frame (the middle of an object and points along its long axis, a spot on
the table, somewhere off the surface). The model adds what real gaze and a real tracker do:

- **fixations and saccades**: the gaze rests on one point of interest for a drawn fixation time
  (``fixation_duration``), then jumps to another one of the same target (a refixation); a new
  target is reached by a saccade (``saccade_speed``, a landing error ``landing_deg``);
- **fixational noise**: a slow drift (random walk, ``drift_deg``/sqrt(s)) that microsaccades
  (``microsaccade_rate``) pull back, plus the tracker's own sample noise (``noise_deg``);
- **a calibration offset**: a constant angular error of ``calibration_offset_deg``, in a
  direction drawn for each user;
- **blinks** (``blink_rate``, ``blink_duration``): samples keep coming with a confidence near
  zero and a wild direction, as Pupil's do; :meth:`GazeUser.double_blink` makes a deliberate
  double blink;
- **lost samples**: single ones (``loss_probability``) and bursts (``loss_burst_rate``) where no
  sample comes at all;
- **glances**: now and then (``glance_rate``) a look at a glance point (e.g. off the surface),
  then back.

Usage (one call per sample period, ``1 / config.rate``)::

    user = GazeUser(UserModelConfig(), np.random.default_rng(7))
    user.look_at("banana", points_eye)          # (N, 3) points in the eye frame
    s = user.sample(t)                          # UserSample(direction or None, confidence) or None (lost)
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np


@dataclass(frozen=True)
class UserModelConfig:
    """The user's and the tracker's numbers (degrees of visual angle, seconds)."""

    rate: float = 120.0
    noise_deg: float = 0.04
    drift_deg: float = 0.08
    microsaccade_rate: float = 1.0
    microsaccade_deg: float = 0.15
    fixation_duration: tuple = (0.3, 0.8)
    saccade_speed: float = 400.0
    landing_deg: float = 0.15
    calibration_offset_deg: float = 0.5
    blink_rate: float = 0.2
    blink_duration: tuple = (0.1, 0.25)
    double_blink_gap: float = 0.25
    confidence: tuple = (0.85, 0.99)
    blink_confidence: tuple = (0.0, 0.1)
    loss_probability: float = 0.02
    loss_burst_rate: float = 0.03
    loss_burst_duration: tuple = (0.15, 0.4)
    glance_rate: float = 0.03
    glance_duration: tuple = (0.3, 0.7)

    def __post_init__(self):
        for name in ("rate", "saccade_speed"):
            if not getattr(self, name) > 0:
                raise ValueError(f"user model {name} must be > 0")
        for name in ("fixation_duration", "blink_duration", "confidence", "blink_confidence",
                     "loss_burst_duration", "glance_duration"):
            lo, hi = getattr(self, name)
            if not 0 <= lo <= hi:
                raise ValueError(f"user model {name} must be (low, high) with 0 <= low <= high")


@dataclass(frozen=True)
class UserSample:
    """One tracker sample: the gaze direction in the eye frame (None in a blink: garbage) and its
    confidence."""

    direction: np.ndarray
    confidence: float
    blinking: bool = False


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def turn(direction, yaw_deg: float, pitch_deg: float) -> np.ndarray:
    """``direction`` turned by ``yaw_deg`` about the eye's y axis and ``pitch_deg`` about its x."""
    a, b = math.radians(yaw_deg), math.radians(pitch_deg)
    ry = np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    rx = np.array([[1, 0, 0], [0, math.cos(b), -math.sin(b)], [0, math.sin(b), math.cos(b)]])
    return ry @ rx @ np.asarray(direction, float)


def angle_deg(a, b) -> float:
    """The angle between two directions (deg)."""
    return math.degrees(math.acos(max(-1.0, min(1.0, float(np.dot(_unit(a), _unit(b)))))))


class GazeUser:
    """One simulated user (one calibration); see the module's docstring."""

    def __init__(self, config: UserModelConfig = UserModelConfig(), rng: Optional[np.random.Generator] = None):
        self.config = config
        self.rng = rng if rng is not None else np.random.default_rng()
        phi = self.rng.uniform(0, 2 * math.pi)
        off = config.calibration_offset_deg
        self.offset = (off * math.cos(phi), off * math.sin(phi))
        self._key = None
        self._points: Optional[np.ndarray] = None
        self._glance_points: Optional[np.ndarray] = None
        self._index = 0
        self._landing = None                       # this fixation's landing error (deg, deg)
        self._saccade = None                       # (t0, t1, the eye's direction at t0)
        self._next_refix = 0.0
        self._drift = np.zeros(2)
        self._t = None
        self._blinks: list = []                    # (start, end) scheduled
        self._next_blink = self._draw_interval(config.blink_rate, 0.0)
        self._burst = None
        self._next_burst = self._draw_interval(config.loss_burst_rate, 0.0)
        self._glance = None                        # (end, index)
        self._next_glance = self._draw_interval(config.glance_rate, 0.0)

    # ------------------------------------------------------------------ intent
    def look_at(self, key, points) -> None:
        """What the user looks at: points of interest (N, 3, eye frame) of the target ``key``.

        The same ``key`` with moved points (the object was lifted) keeps the fixation; a new key
        starts a saccade to one of its points. ``points`` None: the user looks nowhere (no
        samples).
        """
        if points is None:
            self._key, self._points = key, None
            return
        pts = np.atleast_2d(np.asarray(points, float))
        if key != self._key or self._points is None or len(pts) != len(self._points):
            t = self._t if self._t is not None else 0.0
            start = None if self._points is None or self._landing is None else self._eye(t)
            self._key, self._points = key, pts
            self._index = int(self.rng.integers(len(pts)))
            self._start_saccade(t, start)
        else:
            self._points = pts

    def glance_points(self, points) -> None:
        """Where spontaneous glances go (N, 3, eye frame), or None for no glances."""
        self._glance_points = None if points is None else np.atleast_2d(np.asarray(points, float))

    def double_blink(self, t: float) -> None:
        """A deliberate double blink starting at ``t``."""
        c = self.config
        d1, d2 = (self.rng.uniform(*c.blink_duration) for _ in range(2))
        self._blinks += [(t, t + d1), (t + d1 + c.double_blink_gap, t + d1 + c.double_blink_gap + d2)]

    # ------------------------------------------------------------------ internals
    def _draw_interval(self, rate: float, t: float) -> float:
        return math.inf if rate <= 0 else t + float(self.rng.exponential(1.0 / rate))

    def _target_direction(self) -> np.ndarray:
        if self._glance is not None and self._glance_points is not None:
            return _unit(self._glance_points[self._glance[1]])
        return _unit(self._points[self._index])

    def _fixated(self) -> np.ndarray:
        """Where the current fixation lands: the point of interest (it may move: a lifted
        object is followed) turned by this fixation's landing error."""
        return turn(self._target_direction(), *self._landing)

    def _eye(self, t: float) -> np.ndarray:
        """The eye's direction at ``t`` (before drift, offset and noise)."""
        if self._saccade is None:
            return self._fixated()
        t0, t1, start = self._saccade
        f = min(1.0, max(0.0, (t - t0) / (t1 - t0)))
        return _unit(start * (1 - f) + self._fixated() * f)

    def _start_saccade(self, t: float, start: Optional[np.ndarray] = None) -> None:
        """A saccade from ``start`` (the eye's direction now) to the current point of interest;
        with no start (the first target) the eye is there at once."""
        c = self.config
        self._landing = tuple(self.rng.normal(0, c.landing_deg, 2))
        if start is None:
            self._saccade = None
            begin = t
        else:
            amplitude = angle_deg(start, self._fixated())
            self._saccade = (t, t + 0.02 + amplitude / c.saccade_speed, start)
            begin = self._saccade[1]
        self._drift = np.zeros(2)
        self._next_refix = begin + self.rng.uniform(*c.fixation_duration)

    def _advance(self, t: float) -> None:
        c = self.config
        dt = 0.0 if self._t is None else max(0.0, t - self._t)
        self._t = t
        if self._points is None:
            return
        if self._glance is None and t >= self._next_glance and self._glance_points is not None:
            start = self._eye(t)
            self._glance = (t + self.rng.uniform(*c.glance_duration),
                            int(self.rng.integers(len(self._glance_points))))
            self._start_saccade(t, start)
        elif self._glance is not None and t >= self._glance[0]:
            start = self._eye(t)
            self._glance = None
            self._next_glance = self._draw_interval(c.glance_rate, t)
            self._start_saccade(t, start)
        if self._saccade is not None and t >= self._saccade[1]:
            self._saccade = None
        if self._saccade is None:
            if t >= self._next_refix and self._glance is None:
                start = self._eye(t)
                if len(self._points) > 1:
                    step = 1 + int(self.rng.integers(len(self._points) - 1))
                    self._index = (self._index + step) % len(self._points)
                self._start_saccade(t, start)
            elif dt > 0:
                self._drift = self._drift + self.rng.normal(0, c.drift_deg * math.sqrt(dt), 2)
                if self.rng.uniform() < c.microsaccade_rate * dt:
                    self._drift = self._drift * 0.2 + self.rng.normal(0, c.microsaccade_deg * 0.3, 2)

    def _blinking(self, t: float) -> bool:
        c = self.config
        if t >= self._next_blink:
            d = self.rng.uniform(*c.blink_duration)
            self._blinks.append((t, t + d))
            self._next_blink = self._draw_interval(c.blink_rate, t + d)
        self._blinks = [b for b in self._blinks if b[1] > t]
        return any(b[0] <= t < b[1] for b in self._blinks)

    def sample(self, t: float) -> Optional[UserSample]:
        """The tracker's sample at time ``t`` (s, increasing), or None (lost / looking nowhere)."""
        c = self.config
        self._advance(t)
        if self._points is None:
            return None
        # loss: bursts and single samples
        if self._burst is None and t >= self._next_burst:
            self._burst = (t, t + self.rng.uniform(*c.loss_burst_duration))
        if self._burst is not None:
            if t < self._burst[1]:
                return None
            self._burst = None
            self._next_burst = self._draw_interval(c.loss_burst_rate, t)
        if self.rng.uniform() < c.loss_probability:
            return None
        if self._blinking(t):
            wild = turn(self._eye(t), *self.rng.normal(0, 3.0, 2))
            return UserSample(_unit(wild), float(self.rng.uniform(*c.blink_confidence)), blinking=True)
        eye = turn(self._eye(t), self._drift[0] + self.offset[0], self._drift[1] + self.offset[1])
        eye = turn(eye, *self.rng.normal(0, c.noise_deg, 2))
        return UserSample(_unit(eye), float(self.rng.uniform(*c.confidence)))


__all__ = ["GazeUser", "UserModelConfig", "UserSample", "turn", "angle_deg"]
