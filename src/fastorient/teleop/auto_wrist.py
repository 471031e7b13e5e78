"""Automatic wrist control while the user drives: FastOrient's angle on every frame -> wrist_3 (no ROS).

The user moves the camera (joystick, keyboard, gaze); FastOrient runs on every wrist-camera frame,
and :class:`AutoWrist` turns wrist_3 so that the fingers close across the object in view. Each
frame's result is turned into a wrist_3 axis with the wrist angle *at that frame's stamp*
(:class:`JointHistory`), so the processing delay and the wrist's own motion do not bias it:

    axis_i = wrist_3(t_i) - image_sign * gripper_angle_i        (an axis: defined modulo pi)

The target is the axial median of the last ``window`` axes of the tracked region, taken as the
equivalent (``+ k*pi``) within the joint limits nearest the previous target (so a result crossing
+-90 degrees never flips the wrist by 180). :meth:`AutoWrist.command` then moves a set-point
toward it at most at ``max_rate``; the node sends that set-point as the arm bridge's
``wrist_command``.

Rules:

- **deadband with hysteresis**: the wrist starts turning when the error exceeds ``deadband`` and
  stops within ``settle_band`` (smaller), so it neither hunts around the target nor creeps;
- **hysteresis between targets**: the tracked region is the one FastOrient reports (the region
  nearest the image centre); a result whose centroid jumps more than ``switch_distance`` (fraction
  of the image width) from the tracked one is a *candidate*; it replaces the track only after
  ``switch_frames`` such frames in a row, and the wrist holds meanwhile ("switching");
- **hold still** (send one cancel, then nothing) for round objects, when nothing is found, on a
  bad frame (non-finite numbers, no joint angle at its stamp), when the newest frame is older
  than ``max_frame_age``, and while paused (a grasp goal owns the wrist) or switched off;
- **freeze near the object**: when the camera is closer to the object than ``freeze_distance``
  (along the ray through its centroid, from the caller), or the object fills the view (mask area
  over ``freeze_fill`` of the image, or a bounding box over ``freeze_span`` of the image width or
  height), the target is not updated and the wrist holds; it unfreezes only ``freeze_margin``
  beyond those limits (hysteresis), so the end of an approach does not chase noise.

Example::

    aw = AutoWrist(AutoWristConfig())
    aw.observe(Observation(found=True, gripper_angle=a, centroid=(u, v), ...), wrist_at_frame, t)
    out = aw.command(measured_wrist, t)      # at the control rate
    if out.setpoint is not None: send(out.setpoint)
    elif out.cancel: send(nan)
"""
from __future__ import annotations

import bisect
import collections
import math
from dataclasses import dataclass
from typing import Optional, Tuple

from fastorient.control.wrist import WristLimits, wrist_step
from fastorient.vision.axial import axial_difference, axial_median, wrap_axial


@dataclass(frozen=True)
class AutoWristConfig:
    """Gains, bands and limits of automatic wrist control (radians, seconds, metres).

    Attributes:
        window: frames of the tracked region in the axial median (>= 1).
        deadband: [rad] start turning when the error exceeds this.
        settle_band: [rad] stop turning once within this (<= deadband).
        max_rate: [rad/s] the set-point's speed toward the target.
        max_lead: [rad] the set-point never runs further than this ahead of the measured wrist
            (a wrist held by a limit or slowed by the bridge does not wind the set-point up).
        max_frame_age: [s] the newest result older than this: hold ("stale").
        switch_distance: centroid jump (fraction of the image width) that makes a new target.
        switch_frames: consecutive frames a new target must persist to replace the track.
        lost_frames: consecutive not-found frames after which the track is forgotten.
        freeze_distance: [m] closer than this to the object: freeze (0 = off).
        freeze_fill: mask area over this fraction of the image: freeze.
        freeze_span: bounding box over this fraction of the image width or height: freeze.
        freeze_margin: unfreeze only this fraction beyond the freeze limits (hysteresis).
        image_sign: +1 when turning wrist_3 positively turns the image counter-clockwise on
            screen (the simulated UR10 and a camera looking along the flange axis), else -1.
        limits: wrist_3's joint limits (targets are kept inside them).
    """

    window: int = 5
    deadband: float = math.radians(3.0)
    settle_band: float = math.radians(1.0)
    max_rate: float = 0.8
    max_lead: float = 0.3
    max_frame_age: float = 0.5
    switch_distance: float = 0.2
    switch_frames: int = 3
    lost_frames: int = 5
    freeze_distance: float = 0.15
    freeze_fill: float = 0.35
    freeze_span: float = 0.95
    freeze_margin: float = 0.15
    image_sign: float = 1.0
    limits: WristLimits = WristLimits()

    def __post_init__(self):
        if int(self.window) != self.window or self.window < 1:
            raise ValueError(f"window must be an integer >= 1, got {self.window!r}")
        for name in ("deadband", "settle_band", "max_rate", "max_lead", "max_frame_age",
                     "switch_distance", "freeze_fill", "freeze_span"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if self.settle_band > self.deadband:
            raise ValueError(f"settle_band {self.settle_band!r} must not exceed deadband {self.deadband!r}")
        for name in ("switch_frames", "lost_frames"):
            value = getattr(self, name)
            if int(value) != value or value < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        if not (math.isfinite(self.freeze_distance) and self.freeze_distance >= 0):
            raise ValueError(f"freeze_distance must be >= 0 m, got {self.freeze_distance!r}")
        if not (math.isfinite(self.freeze_margin) and self.freeze_margin >= 0):
            raise ValueError(f"freeze_margin must be >= 0, got {self.freeze_margin!r}")
        if self.image_sign not in (1.0, -1.0):
            raise ValueError(f"image_sign must be +1 or -1, got {self.image_sign!r}")


@dataclass(frozen=True)
class Observation:
    """FastOrient's result on one frame, as auto-wrist needs it.

    Attributes:
        found: a target was found.
        gripper_angle: [rad] the closing axis in the image (vision convention).
        is_round: no preferred axis.
        centroid: (u, v) pixels.
        area: mask pixels.
        bbox_size: (width, height) of the bounding box, pixels.
        image_size: (width, height) of the frame, pixels.
        distance: [m] camera to the object along the ray through the centroid; None = unknown.
    """

    found: bool
    gripper_angle: float = 0.0
    is_round: bool = False
    centroid: Tuple[float, float] = (0.0, 0.0)
    area: float = 0.0
    bbox_size: Tuple[float, float] = (0.0, 0.0)
    image_size: Tuple[int, int] = (0, 0)
    distance: Optional[float] = None


@dataclass(frozen=True)
class AutoWristOutput:
    """What to send now, and the state to report.

    Attributes:
        setpoint: wrist_3 set-point to send (rad), or None to send none.
        cancel: send a cancel (NaN) now: the wrist must hold still (once per hold).
        tracking: a set-point is being sent.
        reason: see msg/AutoWristState.msg.
        target: the filtered wrist_3 target (rad) or NaN.
        error: target - measured wrist_3 (rad) or NaN.
        gripper_angle: the filtered gripper angle in the newest frame (rad) or NaN.
        frames: axes in the filter's window.
    """

    setpoint: Optional[float]
    cancel: bool
    tracking: bool
    reason: str
    target: float = math.nan
    error: float = math.nan
    gripper_angle: float = math.nan
    frames: int = 0


class JointHistory:
    """Recent (time, angle) samples of one joint, to read its angle at a frame's stamp.

    Args:
        horizon: [s] samples older than this behind the newest are dropped.
    """

    def __init__(self, horizon: float = 2.0):
        self.horizon = float(horizon)
        self._t: list = []
        self._q: list = []

    def add(self, t: float, angle: float) -> None:
        """Append a sample (non-finite or out-of-order ones are ignored)."""
        if not (math.isfinite(t) and math.isfinite(angle)) or (self._t and t < self._t[-1]):
            return
        self._t.append(float(t))
        self._q.append(float(angle))
        cut = bisect.bisect_left(self._t, self._t[-1] - self.horizon)
        if cut:
            del self._t[:cut], self._q[:cut]

    def latest(self) -> Optional[float]:
        """The newest angle, or None."""
        return self._q[-1] if self._q else None

    def at(self, t: float, tolerance: float = 0.1) -> Optional[float]:
        """The angle at ``t`` (linear interpolation), or None outside the samples by > ``tolerance``."""
        if not self._t or not math.isfinite(t):
            return None
        if t <= self._t[0]:
            return self._q[0] if self._t[0] - t <= tolerance else None
        if t >= self._t[-1]:
            return self._q[-1] if t - self._t[-1] <= tolerance else None
        i = bisect.bisect_right(self._t, t)
        t0, t1, q0, q1 = self._t[i - 1], self._t[i], self._q[i - 1], self._q[i]
        return q0 + (q1 - q0) * (t - t0) / (t1 - t0) if t1 > t0 else q1


def nearest_equivalent(axis: float, anchor: float, limits: WristLimits) -> Optional[float]:
    """The angle ``axis + k*pi`` within ``limits`` nearest ``anchor``, or None if none fits."""
    base = anchor + wrap_axial(axis - anchor)
    candidates = [base + k * math.pi for k in (-2, -1, 0, 1, 2)]
    candidates = [c for c in candidates if limits.lower <= c <= limits.upper]
    return min(candidates, key=lambda c: abs(c - anchor)) if candidates else None


class AutoWrist:
    """The state behind automatic wrist control (see the module docstring for the rules)."""

    def __init__(self, config: Optional[AutoWristConfig] = None, enabled: bool = True):
        self.config = config or AutoWristConfig()
        self.enabled = bool(enabled)
        self.paused = False
        self._axes: collections.deque = collections.deque(maxlen=self.config.window)
        self._reset_track()
        self._setpoint: Optional[float] = None
        self._moving = False
        self._sent_cancel = True   # nothing of ours is active at start
        self._reason = "not_found"
        self._t_frame: Optional[float] = None
        self._frozen = False

    # ------------------------------------------------------------------ inputs
    def _reset_track(self):
        self._axes.clear()
        self._centroid: Optional[Tuple[float, float]] = None
        self._candidate: list = []
        self._misses = 0
        self._target: Optional[float] = None
        self._gripper = math.nan

    def set_enabled(self, enabled: bool) -> None:
        """The user's toggle; off forgets the track (the user turns the wrist)."""
        if bool(enabled) != self.enabled:
            self.enabled = bool(enabled)
            self._reset_track()

    def set_paused(self, paused: bool) -> None:
        """A grasp goal owns the wrist while paused; the track starts over afterwards."""
        if bool(paused) != self.paused:
            self.paused = bool(paused)
            self._reset_track()
            self._setpoint, self._moving = None, False
            self._sent_cancel = True   # the grasp owns wrist_command: never cancel its target

    def observe(self, obs: Observation, wrist_at_frame: Optional[float], t: float) -> str:
        """Take FastOrient's result on a frame stamped ``t``; returns the frame's reason."""
        self._t_frame = t
        reason = self._observe(obs, wrist_at_frame)
        self._reason = reason
        return reason

    def _observe(self, obs, wrist):
        cfg = self.config
        if not obs.found:
            self._misses += 1
            if self._misses >= cfg.lost_frames:
                self._reset_track()
            return "not_found"
        numbers = (obs.gripper_angle, *obs.centroid, obs.area, *obs.bbox_size)
        w, h = obs.image_size
        if (wrist is None or not all(math.isfinite(float(x)) for x in numbers) or w <= 0 or h <= 0
                or (obs.distance is not None and not math.isfinite(obs.distance))):
            return "bad_frame" if wrist is not None else "no_joints"
        self._misses = 0
        if obs.is_round:
            self._reset_track()
            return "round"
        if self._update_freeze(obs):
            return "frozen:" + self._frozen
        axis = wrap_axial(wrist - cfg.image_sign * obs.gripper_angle)
        if self._centroid is not None and math.dist(obs.centroid, self._centroid) > cfg.switch_distance * w:
            self._candidate.append((axis, obs.centroid))
            if len(self._candidate) < cfg.switch_frames:
                return "switching"
            self._axes.clear()
            self._axes.extend(a for a, _ in self._candidate[-cfg.window:])
            self._candidate = []
        else:
            self._candidate = []
            self._axes.append(axis)
        self._centroid = tuple(float(c) for c in obs.centroid)
        median = axial_median(list(self._axes))
        anchor = self._target if self._target is not None else wrist
        target = nearest_equivalent(median, anchor, cfg.limits)
        if target is None:
            return "limits"
        self._target = target
        self._gripper = wrap_axial(cfg.image_sign * (wrist - median))
        return "track"

    def _update_freeze(self, obs) -> bool:
        cfg = self.config
        w, h = obs.image_size
        k = 1.0 - cfg.freeze_margin if self._frozen else 1.0   # leave only well past the limit
        near = (cfg.freeze_distance > 0 and obs.distance is not None
                and obs.distance < cfg.freeze_distance * (1.0 + cfg.freeze_margin if self._frozen else 1.0))
        fills = (obs.area > cfg.freeze_fill * k * w * h or obs.bbox_size[0] > cfg.freeze_span * k * w
                 or obs.bbox_size[1] > cfg.freeze_span * k * h)
        self._frozen = "near" if near else ("fills_view" if fills else False)
        return bool(self._frozen)

    # ----------------------------------------------------------------- output
    def _hold(self, reason, measured=math.nan):
        cancel = not self._sent_cancel
        self._sent_cancel = True
        self._setpoint, self._moving = None, False
        return self._output(None, cancel, reason, measured)

    def _output(self, setpoint, cancel, reason, measured):
        target = self._target if self._target is not None else math.nan
        error = target - measured if math.isfinite(measured) else math.nan
        return AutoWristOutput(setpoint, cancel, setpoint is not None, reason, target, error,
                               self._gripper if self._target is not None else math.nan, len(self._axes))

    def command(self, measured: Optional[float], t: float, dt: float) -> AutoWristOutput:
        """What to send at time ``t``, ``dt`` s after the previous call, with wrist_3 at ``measured``."""
        cfg = self.config
        if self.paused:
            return self._output(None, False, "paused:grasp", math.nan)
        if not self.enabled:
            return self._hold("off")
        if measured is None or not math.isfinite(measured):
            return self._hold("no_joints")
        if self._t_frame is None or t - self._t_frame > cfg.max_frame_age:
            return self._hold("stale", measured)
        if self._reason != "track" or self._target is None:
            return self._hold(self._reason, measured)
        error = self._target - measured
        if abs(error) <= cfg.settle_band or (not self._moving and abs(error) <= cfg.deadband):
            return self._hold("aligned", measured)
        start = self._setpoint if self._setpoint is not None else measured
        start = min(max(start, measured - cfg.max_lead), measured + cfg.max_lead)
        limits = WristLimits(cfg.limits.lower, cfg.limits.upper, cfg.max_rate)
        self._setpoint = wrist_step(start, self._target, max(dt, 1e-6), limits)
        self._moving, self._sent_cancel = True, False
        return self._output(self._setpoint, False, "rotate", measured)


def tracking_error_deg(target: float, measured: float) -> float:
    """|target - measured| as an axis difference in degrees (for logs and benchmarks)."""
    return math.degrees(abs(axial_difference(target, measured)))
