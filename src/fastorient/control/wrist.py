"""Wrist rules: a FastOrient gripper angle becomes a wrist_3 target.

The gripper angle (vision convention: radians in (-pi/2, pi/2], from image +x counter-clockwise
as seen on screen) says where the fingers should close, in the image taken with the wrist at
``current``. The fingers close along the camera's x axis, so the wrist must turn until that axis
lies on the gripper angle. Rotating wrist_3 by ``d`` turns everything in the image by
``image_sign * d`` on screen (``image_sign`` = +1 when the optical axis points along the joint
axis, as on the simulated UR10), so the needed rotation is ``-image_sign * gripper_angle``.

Rules:

- a two-finger gripper is symmetric by pi, so every ``target + k*pi`` is equally good; the
  shortest rotation within the joint limits is taken;
- when a previous target is given, the equivalent target closest to it is taken instead, so an
  estimate that crosses +-90 degrees (e.g. 89 then -89 degrees, the same axis) moves the wrist by
  2 degrees, never by 178;
- no motion for round objects, when nothing was found, for non-finite input, or when the
  rotation is below a dead band;
- :func:`wrist_step` limits the speed toward the target (UR10 wrist: 180 deg/s).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from fastorient.vision.axial import wrap_axial


@dataclass(frozen=True)
class WristLimits:
    """Joint limits of wrist_3 (UR10: +-2 pi rad, 180 deg/s)."""

    lower: float = -2 * math.pi
    upper: float = 2 * math.pi
    max_velocity: float = math.pi

    def __post_init__(self):
        if not (self.lower < self.upper and self.max_velocity > 0):
            raise ValueError(f"invalid wrist limits {self!r}")


@dataclass(frozen=True)
class WristCommand:
    """The outcome of :func:`wrist_target`.

    Attributes:
        target: wrist_3 target (rad); equal to the current angle when not moving.
        rotation: target minus current (rad).
        move: True when the wrist should rotate.
        reason: "rotate", "aligned" (within the dead band), "round", "not_found",
            "invalid" (non-finite input) or "limits" (no equivalent target within the limits).
    """

    target: float
    rotation: float
    move: bool
    reason: str


def wrist_target(current: float, gripper_angle: float, found: bool = True,
                 is_round: bool = False, previous_target: float | None = None,
                 limits: WristLimits = WristLimits(), image_sign: float = 1.0,
                 deadband: float = math.radians(1.0)) -> WristCommand:
    """The wrist_3 target that puts the fingers on ``gripper_angle``.

    Args:
        current: wrist_3 angle when the image(s) were taken (rad).
        gripper_angle: FastOrient's gripper angle in that image (rad, vision convention).
        found: FastOrient found the target.
        is_round: the target is round (no preferred grasp axis).
        previous_target: the last target sent, for continuity across +-90 degrees.
        limits: wrist_3 limits.
        image_sign: +1 if turning wrist_3 positively turns the image counter-clockwise on
            screen, -1 otherwise.
        deadband: rotations smaller than this are not made (rad).
    """
    if not math.isfinite(current):
        return WristCommand(current, 0.0, False, "invalid")
    if not found:
        return WristCommand(current, 0.0, False, "not_found")
    if is_round:
        return WristCommand(current, 0.0, False, "round")
    if not math.isfinite(gripper_angle) or image_sign not in (1.0, -1.0) or (
            previous_target is not None and not math.isfinite(previous_target)):
        return WristCommand(current, 0.0, False, "invalid")
    base = current - image_sign * wrap_axial(gripper_angle)
    candidates = [base + k * math.pi for k in range(-4, 5)]
    candidates = [c for c in candidates if limits.lower <= c <= limits.upper]
    if not candidates:
        return WristCommand(current, 0.0, False, "limits")
    anchor = current if previous_target is None else previous_target
    target = min(candidates, key=lambda c: (abs(c - anchor), abs(c - current)))
    rotation = target - current
    if abs(rotation) < deadband:
        return WristCommand(current, 0.0, False, "aligned")
    return WristCommand(target, rotation, True, "rotate")


def wrist_step(current: float, target: float, dt: float,
               limits: WristLimits = WristLimits()) -> float:
    """The next wrist_3 set-point toward ``target`` after ``dt`` s at most at the speed limit.

    Raises:
        ValueError: non-finite input or ``dt`` not positive.
    """
    if not (math.isfinite(current) and math.isfinite(target) and math.isfinite(dt) and dt > 0):
        raise ValueError(f"bad wrist step input current={current} target={target} dt={dt}")
    target = min(max(target, limits.lower), limits.upper)
    step = limits.max_velocity * dt
    return current + max(-step, min(step, target - current))
