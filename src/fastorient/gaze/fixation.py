"""Fixations by dispersion (I-DT, Salvucci and Goldberg 2000), online, on gaze points (no ROS).

A fixation is a run of samples lasting at least ``min_duration`` whose dispersion stays within
``max_dispersion``. The dispersion of a window is its diameter: the largest distance between two
of its points (as Pupil Labs' dispersion-based fixation detector measures it, in metres on the
table here instead of degrees). Online:

- outside a fixation, each new sample joins the window and the oldest samples leave while the
  dispersion is too large; once the window spans ``min_duration`` a fixation starts;
- inside one, a sample that keeps the dispersion within the limit extends it; one that does not
  ends it, and a new window starts from that sample;
- samples more than ``max_gap`` apart (lost samples, a blink) end the window and any fixation.

:meth:`FixationDetector.add` returns the fixation events of that sample: the current fixation
(``ongoing`` True) when it starts and at every extension, and the final one (``ongoing`` False)
when it ends. A fixation is known by its ``start`` time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np


@dataclass(frozen=True)
class FixationConfig:
    """I-DT's thresholds.

    Attributes:
        max_dispersion: [m] largest distance between two samples of a fixation.
        min_duration: [s] shortest fixation.
        max_gap: [s] samples further apart than this do not belong to one fixation (lost
            samples, a blink; a tracker streaming at 10 Hz still makes fixations).
    """

    max_dispersion: float = 0.01
    min_duration: float = 0.15
    max_gap: float = 0.25

    def __post_init__(self):
        for name in ("max_dispersion", "min_duration", "max_gap"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"fixation {name} must be a finite number > 0, got {value!r}")


@dataclass(frozen=True)
class Fixation:
    """One fixation (so far, while ``ongoing``).

    Attributes:
        start, end: [s] its first and last sample.
        centroid: the mean of its points (3,).
        dispersion: [m] its diameter.
        samples: how many points.
        ongoing: it may still be extended.
    """

    start: float
    end: float
    centroid: np.ndarray
    dispersion: float
    samples: int
    ongoing: bool

    @property
    def duration(self) -> float:
        return self.end - self.start


class FixationDetector:
    """Online I-DT on 3D (or 2D) points."""

    def __init__(self, config: FixationConfig = FixationConfig()):
        self.config = config
        self.reset()

    def reset(self) -> None:
        """Forget the window (no event)."""
        self._t: list[float] = []
        self._p: list[np.ndarray] = []
        self._diameter = 0.0
        self._in_fixation = False

    @property
    def current(self) -> Optional[Fixation]:
        """The ongoing fixation, if any."""
        return self._fixation(True) if self._in_fixation else None

    def _fixation(self, ongoing: bool) -> Fixation:
        pts = np.array(self._p)
        return Fixation(self._t[0], self._t[-1], pts.mean(axis=0), self._diameter, len(pts), ongoing)

    def _end(self) -> list[Fixation]:
        events = [self._fixation(False)] if self._in_fixation else []
        self.reset()
        return events

    def flush(self) -> list[Fixation]:
        """End the current fixation now (the gaze was lost): its final event, if any."""
        return self._end()

    def add(self, t: float, point) -> list[Fixation]:
        """One gaze sample at time ``t`` (s; non-decreasing); returns its fixation events.

        Raises:
            ValueError: a non-finite sample or time going back.
        """
        p = np.asarray(point, dtype=float)
        if not (math.isfinite(t) and np.all(np.isfinite(p))):
            raise ValueError("a gaze sample must be finite")
        if self._t and t < self._t[-1]:
            raise ValueError(f"gaze sample at {t:.3f} s is older than the previous one ({self._t[-1]:.3f} s)")
        events: list[Fixation] = []
        if self._t and t - self._t[-1] > self.config.max_gap:
            events += self._end()
        limit = self.config.max_dispersion
        if self._in_fixation:
            reach = max(float(np.max(np.linalg.norm(np.array(self._p) - p, axis=1))), self._diameter)
            if reach <= limit:
                self._t.append(t)
                self._p.append(p)
                self._diameter = reach
                return events + [self._fixation(True)]
            events += self._end()
        self._t.append(t)
        self._p.append(p)
        self._diameter = _diameter(self._p)
        while self._diameter > limit:
            self._t.pop(0)
            self._p.pop(0)
            self._diameter = _diameter(self._p)
        if self._t[-1] - self._t[0] >= self.config.min_duration - 1e-9:
            self._in_fixation = True
            events.append(self._fixation(True))
        return events


def _diameter(points) -> float:
    if len(points) < 2:
        return 0.0
    pts = np.array(points)
    d = pts[:, None, :] - pts[None, :, :]
    return float(np.sqrt(np.max(np.einsum("ijk,ijk->ij", d, d))))


__all__ = ["FixationConfig", "Fixation", "FixationDetector"]
