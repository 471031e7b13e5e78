"""A gaze point on the wrist-camera image -> camera motion toward it, and dwell -> grasp (no ROS).

The user looks at the object in the camera image (an eye tracker over the screen that shows
the wrist camera). The camera translates in its image plane to bring the gazed point to the
image centre -- proportional to the offset, capped -- and, optionally, advances along its
optical axis while the gaze rests near the centre. Holding the gaze within ``dwell_radius``
for ``dwell_time`` seconds requests the automatic grasp once; the dwell re-arms only after the
gaze leaves that circle (or becomes invalid), so a long stare does not grasp twice.

Coordinates: a gaze point is (u, v) with u to the right and v down, either normalised to
[0, 1] over the image or in pixels (give the image size). Offsets are measured in units of the
image's half-height on both axes, so a circle is a circle on screen. The camera frame matches
the image: x right, y down, z forward; moving the eye-in-hand camera toward the gazed side
brings that point to the centre.

Safety: NaN/inf, out-of-frame points and gaze older than ``timeout`` give no motion and reset
the dwell.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

from fastorient.teleop.joystick import ZERO, cap_speed


@dataclass
class GazeConfig:
    """Gains and limits of gaze control.

    Attributes:
        gain: camera speed (m/s) per unit offset (one image half-height from the centre).
        max_speed: cap on the translation speed (m/s).
        center_radius: offsets below this (half-heights) give no lateral motion -- the target
            is centred; it also gates ``approach_speed``.
        approach_speed: forward speed (m/s) while the gaze is inside ``center_radius``; 0 keeps
            the camera at its distance (the grasp's final approach comes after SERVO).
        dwell_radius: the gaze must stay within this distance (half-heights) of where the dwell
            started.
        dwell_time: seconds of dwell that request a grasp; 0 disables dwell grasping.
        timeout: a gaze sample older than this (s) is stale: no motion, dwell reset.
    """

    gain: float = 0.08
    max_speed: float = 0.05
    center_radius: float = 0.08
    approach_speed: float = 0.0
    dwell_radius: float = 0.1
    dwell_time: float = 1.5
    timeout: float = 0.3

    def __post_init__(self):
        for name in ("gain", "center_radius", "approach_speed", "dwell_radius", "dwell_time"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"gaze {name} must be finite and >= 0, got {value!r}")
        for name in ("max_speed", "timeout"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"gaze {name} must be > 0, got {value!r}")


@dataclass(frozen=True)
class GazeCommand:
    """What the gaze asks for at one instant.

    Attributes:
        linear: camera-frame translation velocity (m/s): x right, y down, z forward.
        valid: the newest gaze sample is usable (finite, in frame, fresh).
        grasp: a dwell just completed (true once per dwell).
        dwell_progress: fraction of ``dwell_time`` held so far, in [0, 1].
        problem: why the gaze is not usable, else "".
    """

    linear: Tuple[float, float, float] = ZERO
    valid: bool = False
    grasp: bool = False
    dwell_progress: float = 0.0
    problem: str = ""

    @property
    def moving(self) -> bool:
        return any(v != 0.0 for v in self.linear)


def normalize_gaze(u: float, v: float, width: Optional[float] = None,
                   height: Optional[float] = None) -> Tuple[float, float]:
    """A gaze point -> normalised image coordinates in [0, 1] (u right, v down).

    Args:
        u, v: the point, normalised when ``width``/``height`` are None, else in pixels.
        width, height: the image size in pixels, when the point is in pixels.

    Raises:
        ValueError: non-finite coordinates, a bad image size, or a point outside the image.
    """
    u, v = float(u), float(v)
    if not (math.isfinite(u) and math.isfinite(v)):
        raise ValueError(f"gaze point ({u}, {v}) is not finite")
    if (width is None) != (height is None):
        raise ValueError("give both image width and height for pixel gaze, or neither")
    if width is not None:
        if not (width > 0 and height > 0):
            raise ValueError(f"image size {width}x{height} must be positive")
        u, v = u / float(width), v / float(height)
    if not (0.0 <= u <= 1.0 and 0.0 <= v <= 1.0):
        raise ValueError(f"gaze point ({u:.3f}, {v:.3f}) (normalised) is outside the image")
    return u, v


class GazeController:
    """Gaze samples in, :class:`GazeCommand` out; keeps the dwell state.

    Args:
        config: gains and limits.
        aspect: image width / height (to measure offsets in half-heights on both axes).
    """

    def __init__(self, config: Optional[GazeConfig] = None, aspect: float = 4.0 / 3.0):
        if not (math.isfinite(aspect) and aspect > 0):
            raise ValueError(f"aspect must be > 0, got {aspect!r}")
        self.config = config or GazeConfig()
        self.aspect = float(aspect)
        self._point: Optional[Tuple[float, float]] = None   # offsets (half-heights)
        self._t: Optional[float] = None
        self._dwell_anchor: Optional[Tuple[float, float]] = None
        self._dwell_start: Optional[float] = None
        self._dwell_fired = False

    def reset(self) -> None:
        """Forget the gaze and the dwell (e.g. while a grasp runs)."""
        self._point = None
        self._t = None
        self._reset_dwell()

    def _reset_dwell(self) -> None:
        self._dwell_anchor = None
        self._dwell_start = None
        self._dwell_fired = False

    def _offset(self, u: float, v: float) -> Tuple[float, float]:
        return ((u - 0.5) * 2.0 * self.aspect, (v - 0.5) * 2.0)

    def _motion(self, offset: Tuple[float, float]) -> Tuple[float, float, float]:
        cfg = self.config
        dist = math.hypot(*offset)
        if dist < cfg.center_radius:
            return (0.0, 0.0, cfg.approach_speed) if cfg.approach_speed else ZERO
        return cap_speed((cfg.gain * offset[0], cfg.gain * offset[1], 0.0), cfg.max_speed)

    def update(self, u: float, v: float, t: float, width: Optional[float] = None,
               height: Optional[float] = None) -> GazeCommand:
        """Take one gaze sample at time ``t`` (s) and return the command.

        Args:
            u, v: the gaze point (normalised, or pixels with ``width``/``height``).
            t: the sample's time, on the clock later passed to :meth:`command`.
        """
        if self._t is not None and t - self._t > self.config.timeout:
            self._reset_dwell()   # a gap in the samples: the dwell was not observed
        try:
            nu, nv = normalize_gaze(u, v, width, height)
        except (TypeError, ValueError) as err:
            self._point, self._t = None, t
            self._reset_dwell()
            return GazeCommand(problem=str(err))
        offset = self._offset(nu, nv)
        self._point, self._t = offset, t
        cfg = self.config
        grasp = False
        progress = 0.0
        if cfg.dwell_time > 0:
            anchor = self._dwell_anchor
            if anchor is None or math.hypot(offset[0] - anchor[0], offset[1] - anchor[1]) > cfg.dwell_radius:
                self._dwell_anchor, self._dwell_start, self._dwell_fired = offset, t, False
            held = t - self._dwell_start
            progress = min(1.0, max(0.0, held / cfg.dwell_time))
            if held >= cfg.dwell_time and not self._dwell_fired:
                self._dwell_fired = True
                grasp = True
        return GazeCommand(linear=self._motion(offset), valid=True, grasp=grasp, dwell_progress=progress)

    def command(self, t: float) -> GazeCommand:
        """The held motion at time ``t``: from the last valid sample while fresh, else zero."""
        if self._point is None or self._t is None or t - self._t > self.config.timeout:
            if self._t is not None and t - self._t > self.config.timeout:
                self._reset_dwell()
            return GazeCommand(problem="no gaze" if self._t is None else
                               ("stale gaze" if self._point is not None else "invalid gaze"))
        progress = 0.0
        if self.config.dwell_time > 0 and self._dwell_start is not None:
            progress = min(1.0, max(0.0, (self._t - self._dwell_start) / self.config.dwell_time))
        return GazeCommand(linear=self._motion(self._point), valid=True, dwell_progress=progress)
