"""The SERVO stage, one implementation for the grasp supervisor and servo_node.

Given FastOrient's detection on each new wrist frame, :class:`ServoStage` sets the ViSP moment
servo's goal once (the target centred, and as close as its long axis still fits ``fit`` of the
image's short side, between ``min_depth`` and ``max_depth``), steps it, and says when it is
done: converged, good enough after ``max_steps``, or lost after ``lost_frames`` frames without
the target. When another region becomes the one nearest the centre (its area jumps by more than
``switch_ratio`` from one step to the next: a tool's shaft seen apart from its handle), the goal
is set anew for it from the depth the servo has measured so far. When the target reaches the
image's border band (``border`` of the short side: a part the goal did not count, such as a white
toothbrush head on a white table, has come into view), the goal is set anew farther back, never
closer, so that it fits again: the detector learns the background in that band, and a target
that crosses it comes and goes, and the servo would chase it. The wrist is held: nothing
turns about the optical axis (the wrist rules have already turned it).

The defaults here are the project's only servo defaults: the supervisor's ``servo_*`` parameters
and servo_node's parameters take theirs from :class:`ServoConfig`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from fastorient.control.servo import VispMomentServo, desired_area_for_depth
from fastorient.vision.params import Params


@dataclass(frozen=True)
class ServoConfig:
    """The servo's knobs.

    Attributes:
        gain: ViSP's constant gain lambda (1/s).
        max_linear, max_angular: twist caps (m/s, rad/s).
        position_tolerance: feature error (m, normalised features) that counts as converged.
        settle_steps: consecutive steps within tolerance before converged.
        min_steps: steps before convergence may end the stage.
        max_steps: the stage ends after this many steps (0 = never): "good enough" when the
            position error is below ``accept_error``, else "not converged".
        accept_error: see ``max_steps`` (m): the gripper's 14 cm opening forgives a few mm.
        lost_frames: consecutive frames without the target that end the stage ("lost").
        min_depth, max_depth: the servo never aims closer / farther than this (m).
        fit: the servo aims where the target's long axis spans at most this fraction of the
            image's smaller side (so its moments stay whole, and FastOrient's improved mode, which
            learns the background from the image border, still sees the border).
        switch_ratio: an area change by more than this factor between two steps is another region.
        border: the border band, a fraction of the image's short side (FastOrient's
            ``Params.border_fraction``): a target reaching into it moves the goal farther back.
    """

    gain: float = 2.5
    max_linear: float = 0.15
    max_angular: float = 0.5
    position_tolerance: float = 0.003
    settle_steps: int = 2
    min_steps: int = 2
    max_steps: int = 60
    accept_error: float = 0.006
    lost_frames: int = 5
    min_depth: float = 0.12
    max_depth: float = 0.35
    fit: float = 0.8
    switch_ratio: float = 1.5
    border: float = Params.border_fraction

    def __post_init__(self):
        if not (math.isfinite(self.accept_error) and self.accept_error >= 0):
            raise ValueError(f"ServoConfig.accept_error must be a finite number >= 0, got {self.accept_error!r}")
        if not (isinstance(self.border, (int, float)) and math.isfinite(self.border) and 0 <= self.border < 0.5):
            raise ValueError(f"ServoConfig.border must be a fraction in [0, 0.5), got {self.border!r}")
        for name in ("gain", "max_linear", "max_angular", "position_tolerance", "min_depth", "max_depth", "fit", "switch_ratio"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"ServoConfig.{name} must be a finite number > 0, got {value!r}")
        for name in ("settle_steps", "lost_frames"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"ServoConfig.{name} must be >= 1, got {getattr(self, name)!r}")
        if self.min_depth > self.max_depth:
            raise ValueError(f"ServoConfig.min_depth {self.min_depth} > max_depth {self.max_depth}")


def shows_last_twist(frame_stamp: Optional[float], twist_sent: Optional[float]) -> bool:
    """Whether a frame taken at ``frame_stamp`` may be stepped on, the last servo twist having
    been sent at ``twist_sent`` (same clock; None: unknown or none sent).

    A frame taken before the last twist was sent (a camera with latency: a slow renderer, a
    network) shows an error that twist is already correcting: stepping on it again overshoots,
    and with 0.3-0.4 s of latency the servo runs out of steps. Skipping such frames slows the
    servo down instead. Without latency every new frame qualifies.
    """
    return frame_stamp is None or twist_sent is None or frame_stamp >= twist_sent


#: ServoStep.status values that end the stage.
DONE = ("converged", "good enough", "lost", "not converged")


@dataclass(frozen=True)
class ServoStep:
    """One frame's outcome.

    Attributes:
        status: "servoing" (a twist to send), "not seen" (target missing, hold), "error" (ViSP
            could not use the mask, hold), or a final one: "converged", "good enough", "lost",
            "not converged".
        twist: (6,) camera twist to send (zeros unless servoing).
        message: a human-readable note.
        command: the ViSP step's :class:`~fastorient.control.servo.ServoCommand`, or None.
    """

    status: str
    twist: np.ndarray
    message: str = ""
    command: Optional[object] = None

    @property
    def done(self) -> bool:
        """The stage is over (see :data:`DONE`)."""
        return self.status in DONE

    @property
    def ok(self) -> bool:
        """Over, with the camera where the grasp can go on from."""
        return self.status in ("converged", "good enough")


def goal_for(det, intrinsics, depth_now: float, config: ServoConfig) -> tuple[float, float]:
    """(desired area px, target depth m): centred, and as close as the target still fits."""
    major = det.major_axis if math.isfinite(det.major_axis) else 0.0
    fit_px = config.fit * min(intrinsics.width, intrinsics.height)
    depth_fit = depth_now * major / fit_px if fit_px > 0 else depth_now
    target = min(config.max_depth, max(config.min_depth, depth_fit))
    return desired_area_for_depth(float(det.area), depth_now, target), target


class ServoStage:
    """Servo the camera onto the target, frame by frame.

    Args:
        config: :class:`ServoConfig`.
        intrinsics: the camera's :class:`~fastorient.control.intrinsics.Intrinsics`.
        depth_now: the camera-to-target distance now (m), which calibrates area -> depth.
        servo_factory: ``f(intrinsics, desired_area_px, depth) -> VispMomentServo``-like (tests);
            None builds a :class:`VispMomentServo` from ``config``.
    """

    def __init__(self, config: ServoConfig, intrinsics, depth_now: float,
                 servo_factory: Optional[Callable] = None):
        if not (math.isfinite(depth_now) and depth_now > 0):
            raise ValueError(f"depth_now must be a positive distance, got {depth_now!r}")
        self.config = config
        self.intrinsics = intrinsics
        self.depth_now = float(depth_now)
        self.servo_factory = servo_factory or self._make_servo
        self.servo = None
        self.last = None          # the newest ServoCommand
        self.retargets = 0
        self.target_depth = math.nan  # the goal's depth (m)
        self.converged = False
        self._lost = 0
        self._ref = None          # the detection followed last

    def _make_servo(self, intrinsics, desired_area_px, depth):
        c = self.config
        return VispMomentServo(intrinsics, desired_area_px, depth, gain=c.gain, max_linear=c.max_linear,
                               max_angular=c.max_angular, position_tolerance=c.position_tolerance,
                               settle_steps=c.settle_steps)

    @property
    def steps(self) -> int:
        """Servo steps taken."""
        return 0 if self.last is None else int(self.last.steps)

    @property
    def error(self) -> float:
        """The last position error norm (m), NaN before the first step."""
        return float("nan") if self.last is None else float(np.linalg.norm(self.last.error_vector[:3]))

    @property
    def depth_estimate(self) -> float:
        """The servo's depth estimate from the area (m), or the starting depth before any step."""
        if self.last is not None and self.last.depth_estimate > 0:
            return float(self.last.depth_estimate)
        return self.depth_now

    def good_enough(self) -> bool:
        """The last position error is below ``accept_error``."""
        return self.last is not None and self.error < self.config.accept_error

    def _hold(self, status, message):
        return ServoStep(status, np.zeros(6), message)

    def step(self, det) -> ServoStep:
        """One frame: ``det`` is FastOrient's Detection on it (found or not)."""
        c = self.config
        if not det.found:
            self._lost += 1
            if self._lost >= c.lost_frames:
                return self._hold("lost", f"target lost for {self._lost} frames")
            return self._hold("not seen", f"target not seen ({self._lost}/{c.lost_frames})")
        if self.servo is None:
            area, self.target_depth = goal_for(det, self.intrinsics, self.depth_now, c)
            self.servo = self.servo_factory(self.intrinsics, area, self.target_depth)
        elif self.last is not None and self.last.depth_estimate > 0 and hasattr(self.servo, "set_desired"):
            switched = self._switched(det)
            if switched or self._at_border(det):  # the goal is worked out only then, not every frame
                area, depth = goal_for(det, self.intrinsics, self.last.depth_estimate, c)
                if switched or depth > self.target_depth + 1e-6:
                    self.servo.set_desired(area, depth)
                    self.target_depth = depth
                    self.retargets += 1
        self._ref = det
        try:
            cmd = self.servo.step(det.mask)
        except (ValueError, RuntimeError) as exc:  # a mask ViSP cannot use counts as a lost frame
            self._lost += 1
            if self._lost >= c.lost_frames:
                return self._hold("lost", f"target lost: {exc}")
            return self._hold("error", f"servo: {exc}")
        self._lost = 0   # seen and used: a frame ViSP could not use does not reset the count
        self.last = cmd
        if cmd.converged and cmd.steps >= c.min_steps:
            self.converged = True
            return ServoStep("converged", np.zeros(6), f"converged after {cmd.steps} steps", cmd)
        if c.max_steps and cmd.steps >= c.max_steps:
            if self.good_enough():
                return ServoStep("good enough", np.zeros(6),
                                 f"{cmd.steps} steps, error {self.error * 1000:.1f} mm", cmd)
            return ServoStep("not converged", np.zeros(6), f"servo not converged after {cmd.steps} steps", cmd)
        twist = np.asarray(cmd.twist, dtype=float)
        if not np.all(np.isfinite(twist)):
            return self._hold("error", "servo: non-finite twist")
        return ServoStep("servoing", twist, f"servo error {self.error * 1000:.1f} mm", cmd)

    def _at_border(self, det) -> bool:
        """The target's box reaches into the image's border band."""
        k = self.intrinsics
        band = self.config.border * min(k.width, k.height)
        x, y, w, h = det.bbox
        return x < band or y < band or x + w > k.width - band or y + h > k.height - band

    def _switched(self, det) -> bool:
        ref = self._ref
        if ref is None or not ref.found or ref.area <= 0:
            return False
        ratio = det.area / ref.area
        return not (1.0 / self.config.switch_ratio <= ratio <= self.config.switch_ratio)


__all__ = ["ServoConfig", "ServoStage", "ServoStep", "goal_for", "DONE"]
