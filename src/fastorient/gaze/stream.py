"""A tracker's surface samples -> world gaze points, raw gaze and blinks (what gaze_node does, no ROS).

Each sample's tracker timestamp is mapped onto the local clock (:class:`~.sample.SourceClock`):
its age is how long before its arrival it was taken. A sample is *accepted* when it is on the
surface with at least ``min_confidence`` and not older than ``max_age``; accepted samples become
world points on the table (:class:`~.surface.SurfaceMap`). Blinks are found on every sample's
confidence (:class:`~.blink.BlinkDetector`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from fastorient.gaze.blink import Blink, BlinkDetector
from fastorient.gaze.sample import GazeSample, SourceClock
from fastorient.gaze.surface import SurfaceMap


@dataclass(frozen=True)
class GazePoint:
    """One sample after the stream.

    Attributes:
        sample: the tracker's sample.
        age: [s] how long before its arrival it was taken.
        point: the world point on the table (3,), None when not accepted.
        reason: why it was not accepted ('' when it was): "off surface", "low confidence",
            "stale".
    """

    sample: GazeSample
    age: float
    point: Optional[np.ndarray]
    reason: str = ""

    @property
    def accepted(self) -> bool:
        return self.point is not None


@dataclass
class StreamOutput:
    """What one batch of samples gave."""

    points: list = field(default_factory=list)     # GazePoint, every sample in order
    blinks: list = field(default_factory=list)     # Blink (local clock)


class GazeStream:
    """Filter, time and map one tracker's samples.

    Args:
        surface: the surface's map onto the table.
        min_confidence: samples below it are not used for gaze (Pupil's usual 0.6).
        max_age: [s] older samples are stale (not used).
        blinks: a BlinkDetector, or None for none.
    """

    def __init__(self, surface: SurfaceMap, min_confidence: float = 0.6, max_age: float = 0.5,
                 blinks: Optional[BlinkDetector] = None):
        if not 0 <= min_confidence <= 1:
            raise ValueError(f"min_confidence must be in [0, 1], got {min_confidence}")
        if not (math.isfinite(max_age) and max_age > 0):
            raise ValueError(f"max_age must be a finite number > 0, got {max_age}")
        self.surface, self.min_confidence, self.max_age = surface, float(min_confidence), float(max_age)
        self.blink_detector = blinks
        self.clock = SourceClock()
        self.counts = {"accepted": 0, "off surface": 0, "low confidence": 0, "stale": 0}

    def process(self, samples, arrival: float) -> StreamOutput:
        """The samples of one read, which arrived at ``arrival`` (local clock, s)."""
        out = StreamOutput()
        samples = list(samples)
        for s in samples:
            if math.isfinite(s.timestamp):
                self.clock.observe(s.timestamp, arrival)
        for s in samples:
            # a sample without a timestamp is taken as just arrived
            local = self.clock.to_local(s.timestamp) if math.isfinite(s.timestamp) else arrival
            age = max(0.0, arrival - local)
            if self.blink_detector is not None:
                blink: Optional[Blink] = self.blink_detector.add(local, s.confidence)
                if blink is not None:
                    out.blinks.append(blink)
            if not s.on_surf:
                reason = "off surface"
            elif s.confidence < self.min_confidence:
                reason = "low confidence"
            elif age > self.max_age:
                reason = "stale"
            else:
                reason = ""
            point = self.surface.to_world(s.x, s.y) if not reason else None
            self.counts[reason or "accepted"] += 1
            out.points.append(GazePoint(s, age, point, reason))
        return out


__all__ = ["GazePoint", "GazeStream", "StreamOutput"]
