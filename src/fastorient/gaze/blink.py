"""Blinks from the tracker's confidence (no ROS).

While the eye is closed the tracker cannot see the pupil: its samples keep coming with a
confidence near zero (Pupil's blink detector looks for the same drop and rise). A blink is a run
of samples below ``low`` confidence lasting between ``min_duration`` and ``max_duration``,
between samples at or above ``high``. A gap without samples (lost tracking) is not a blink.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional


@dataclass(frozen=True)
class Blink:
    """One blink: [s] when the confidence dropped and when it came back."""

    start: float
    end: float

    @property
    def duration(self) -> float:
        return self.end - self.start


class BlinkDetector:
    """Confidence samples in, :class:`Blink` out.

    Args:
        low: below this the eye counts as closed.
        high: at or above this it counts as open.
        min_duration, max_duration: [s] the closed run's length for a blink.
        max_gap: [s] samples further apart than this break a run (lost tracking).
    """

    def __init__(self, low: float = 0.3, high: float = 0.6, min_duration: float = 0.05,
                 max_duration: float = 0.5, max_gap: float = 0.1):
        if not (0 <= low <= high <= 1):
            raise ValueError(f"blink thresholds need 0 <= low <= high <= 1, got {low}, {high}")
        if not (0 < min_duration < max_duration and max_gap > 0):
            raise ValueError("blink durations need 0 < min_duration < max_duration and max_gap > 0")
        self.low, self.high = low, high
        self.min_duration, self.max_duration, self.max_gap = min_duration, max_duration, max_gap
        self._open_seen = False
        self._closed_since: Optional[float] = None
        self._last_t: Optional[float] = None

    def add(self, t: float, confidence: float) -> Optional[Blink]:
        """One sample; the blink that it ends, if any."""
        if not (math.isfinite(t) and math.isfinite(confidence)):
            return None
        if self._last_t is not None and t - self._last_t > self.max_gap:
            self._closed_since = None          # lost tracking: whatever ran is not a blink
            self._open_seen = False
        self._last_t = t
        if confidence < self.low:
            if self._closed_since is None and self._open_seen:
                self._closed_since = t
            return None
        if confidence >= self.high:
            blink = None
            if self._closed_since is not None:
                duration = t - self._closed_since
                if self.min_duration <= duration <= self.max_duration:
                    blink = Blink(self._closed_since, t)
            self._closed_since = None
            self._open_seen = True
            return blink
        return None


__all__ = ["Blink", "BlinkDetector"]
