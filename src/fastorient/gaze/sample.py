"""One gaze sample on a tracked surface, and the map of a tracker's clock onto the local clock.

Surface coordinates are Pupil's: normalised over the surface, origin at its bottom-left corner,
x to the right, y up; ``on_surf`` is true inside [0, 1] x [0, 1].
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass


@dataclass(frozen=True)
class GazeSample:
    """A gaze point on a surface.

    Attributes:
        x, y: surface coordinates (origin bottom-left, 0..1 on the surface).
        confidence: the tracker's confidence, 0..1 (Pupil: pupil detection quality; low in blinks).
        on_surf: the point lies on the surface.
        timestamp: [s] in the tracker's clock (Pupil time, LSL's local_clock); NaN when the
            tracker gave none (the sample is then taken as just arrived).
    """

    x: float
    y: float
    confidence: float
    on_surf: bool
    timestamp: float

    def usable(self, min_confidence: float) -> bool:
        """On the surface, finite, and at least ``min_confidence``."""
        return bool(self.on_surf and self.confidence >= min_confidence
                    and math.isfinite(self.x) and math.isfinite(self.y))


def on_surface(x: float, y: float) -> bool:
    """Pupil's ``on_surf``: inside the unit square."""
    return 0.0 <= x <= 1.0 and 0.0 <= y <= 1.0


class SourceClock:
    """Maps a tracker's timestamps onto the local clock.

    Every sample of a batch is observed first (:meth:`observe`), then mapped (:meth:`to_local`):
    the newest sample of a batch is the least delayed one. The offset is the smallest ``arrival - timestamp`` seen in the last ``window`` seconds (the
    least delayed sample); a sample that disagrees with it by more than ``jump`` seconds means
    the tracker's clock was reset (Pupil Capture restarted): the estimate starts again.
    """

    def __init__(self, window: float = 10.0, jump: float = 1.0):
        if not (window > 0 and jump > 0):
            raise ValueError("window and jump must be > 0")
        self.window, self.jump = float(window), float(jump)
        self._deltas: deque = deque()   # (arrival, arrival - timestamp)
        self.resets = 0

    def observe(self, timestamp: float, arrival: float) -> None:
        """A sample taken at ``timestamp`` (tracker clock) arrived at ``arrival`` (local clock)."""
        delta = arrival - timestamp
        if self._deltas and abs(delta - self.offset) > self.jump:
            self._deltas.clear()
            self.resets += 1
        self._deltas.append((arrival, delta))
        while self._deltas and self._deltas[0][0] < arrival - self.window:
            self._deltas.popleft()

    @property
    def offset(self) -> float:
        """local - tracker clock (s); ValueError before the first sample."""
        if not self._deltas:
            raise ValueError("no sample observed yet")
        return min(d for _, d in self._deltas)

    def to_local(self, timestamp: float) -> float:
        """``timestamp`` (tracker clock) in the local clock."""
        return timestamp + self.offset


__all__ = ["GazeSample", "SourceClock", "on_surface"]
