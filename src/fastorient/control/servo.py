"""The Python face of the ViSP moment servo: the final approach after the wrist rotation.

The control law lives in C++ (:mod:`fastorient.control._visp_servo`, ViSP's ``vpServo`` with the
moment features ``vpFeatureMomentGravityCenterNormalized`` and ``vpFeatureMomentAreaNormalized``,
the current interaction matrix and the camera's three translations). The servo centres the target
and brings it to the grasp distance with the wrist held: it never rotates the camera (the wrist
rules turn wrist_3 before it runs). This module only converts units and conventions, caps the
twist and keeps the convergence bookkeeping:

- intrinsics from a K matrix, a ``sensor_msgs/CameraInfo``-like object, or any object with
  ``fx, fy, cx, cy, width, height``;
- the measured angle in FastOrient's convention (long axis from image +x, counter-clockwise as
  seen on screen, radians, modulo pi), which is minus ViSP's alpha;
- the twist scaled down as a whole (its direction kept) to the linear and angular caps;
- converged once the position error (metres: the features xn, yn and an are lengths) stays
  under its tolerance for ``settle_steps`` steps in a row.

The twist is the camera's velocity in the camera frame, ViSP's convention: x right, y down,
z forward (the optical frame of REP 103), ``(vx, vy, vz, wx, wy, wz)`` in m/s and rad/s.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from fastorient.control import _visp_servo
from fastorient.control.intrinsics import Intrinsics
from fastorient.vision.axial import wrap_axial

@dataclass(frozen=True)
class ServoCommand:
    """One servo step's output.

    Attributes:
        twist: (6,) capped camera twist (vx, vy, vz, wx, wy, wz), camera frame, m/s and rad/s;
            the rotations are always 0 (the wrist is held).
        error: norm of the feature error ViSP servoed on this step.
        converged: the tolerance has held for ``settle_steps`` consecutive steps.
        error_vector: (3,) (xn - xn*, yn - yn*, an - an*), metres.
        raw_twist: (6,) the twist ViSP computed, before capping.
        object_angle: the target's long-axis angle now, FastOrient's convention (rad).
        area_px: the target's image area now (pixels).
        centroid: (u, v) of the target now (pixels).
        depth_estimate: an, the depth estimate from the area (m).
        steps: steps since the last reset.
    """

    twist: np.ndarray
    error: float
    converged: bool
    error_vector: np.ndarray = field(default_factory=lambda: np.zeros(3))
    raw_twist: np.ndarray = field(default_factory=lambda: np.zeros(6))
    object_angle: float = 0.0
    area_px: float = 0.0
    centroid: tuple = (0.0, 0.0)
    depth_estimate: float = 0.0
    steps: int = 0


def desired_area_for_depth(area_px, depth, grasp_depth):
    """The image area a planar target will have at the grasp distance.

    The area of a planar object facing the camera scales with 1 / Z^2.

    Args:
        area_px: the target's area now (pixels).
        depth: the distance to the target now (m), e.g. from the simulator or a depth sensor.
        grasp_depth: the camera-to-object distance at which the gripper closes (m).

    Returns:
        The desired area in pixels.

    Raises:
        ValueError: a non-positive or non-finite argument.
    """
    for name, value in (("area_px", area_px), ("depth", depth), ("grasp_depth", grasp_depth)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite positive number, got {value!r}")
    return float(area_px) * (float(depth) / float(grasp_depth)) ** 2


def desired_area_for_size(object_area_m2, grasp_depth, fx, fy):
    """The image area (pixels) of a planar object of known area seen face-on at grasp distance.

    Args:
        object_area_m2: the object's projected area (m^2), e.g. from its model.
        grasp_depth: the camera-to-object distance at which the gripper closes (m).
        fx, fy: focal lengths (pixels).

    Returns:
        The desired area in pixels.

    Raises:
        ValueError: a non-positive or non-finite argument.
    """
    for name, value in (("object_area_m2", object_area_m2), ("grasp_depth", grasp_depth), ("fx", fx), ("fy", fy)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite positive number, got {value!r}")
    return float(object_area_m2) * float(fx) * float(fy) / float(grasp_depth) ** 2


def cap_twist(twist, max_linear, max_angular):
    """Scale a twist down as a whole so that |v| <= max_linear and |w| <= max_angular.

    Scaling both parts by one factor keeps the direction of motion in feature space, so the
    capped command still moves along ViSP's straight-line error decrease, only slower.

    Args:
        twist: (6,) (vx, vy, vz, wx, wy, wz).
        max_linear: cap on the translation speed (m/s).
        max_angular: cap on the rotation speed (rad/s).

    Returns:
        (6,) float array, the capped twist.
    """
    twist = np.asarray(twist, dtype=float).reshape(6)
    linear = float(np.linalg.norm(twist[:3]))
    angular = float(np.linalg.norm(twist[3:]))
    scale = 1.0
    if linear > max_linear:
        scale = min(scale, max_linear / linear)
    if angular > max_angular:
        scale = min(scale, max_angular / angular)
    return twist * scale


class VispMomentServo:
    """Image-moment visual servo to the grasp pose, with caps and convergence bookkeeping.

    Args:
        intrinsics: an object with fx, fy, cx, cy, width, height (pixels), or a
            CameraInfo-like object with K, width, height. See also :meth:`from_k`.
        desired_area_px: the target's image area at grasp distance (see
            :func:`desired_area_for_depth`).
        grasp_depth: the camera-to-object distance at which the gripper closes (m).
        gain: ViSP's constant gain lambda (1/s).
        max_linear: translation speed cap (m/s).
        max_angular: rotation speed cap (rad/s; the servo's twist has no rotation, so this only
            matters as part of :func:`cap_twist`).
        position_tolerance: bound on |(e_xn, e_yn, e_an)| (m) to count as converged.
        settle_steps: consecutive steps within tolerance before ``converged``.
        threshold: uint8 masks count pixels strictly above it.
        min_area_px: a mask with fewer object pixels is an error (target lost).

    Raises:
        ValueError: bad intrinsics, gains, caps or tolerances.
    """

    def __init__(self, intrinsics, desired_area_px, grasp_depth, gain=0.5, max_linear=0.05,
                 max_angular=0.5, position_tolerance=0.002, settle_steps=3, threshold=127,
                 min_area_px=20.0):
        intr = Intrinsics.coerce(intrinsics)
        fx, fy, cx, cy, width, height = intr.fx, intr.fy, intr.cx, intr.cy, intr.width, intr.height
        for name, value in (("max_linear", max_linear), ("max_angular", max_angular),
                            ("position_tolerance", position_tolerance)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite positive number, got {value!r}")
        if int(settle_steps) < 1:
            raise ValueError(f"settle_steps must be >= 1, got {settle_steps!r}")
        self._servo = _visp_servo.MomentServo(
            fx, fy, cx, cy, width, height, desired_area_px=float(desired_area_px), desired_depth=float(grasp_depth),
            lambda_=float(gain), threshold=int(threshold), min_area_px=float(min_area_px))
        self.max_linear = float(max_linear)
        self.max_angular = float(max_angular)
        self.position_tolerance = float(position_tolerance)
        self.settle_steps = int(settle_steps)
        self._steps = 0
        self._settled = 0

    @classmethod
    def from_k(cls, k, width, height, desired_area_px, grasp_depth, **kwargs):
        """Build from a 3x3 (or 9-element, row-major as in CameraInfo) K matrix and the image size."""
        return cls(Intrinsics.from_k(k, width, height), desired_area_px, grasp_depth, **kwargs)

    @property
    def steps(self):
        """Steps since the last :meth:`reset`."""
        return self._steps

    @property
    def converged(self):
        """Whether the tolerances have held for ``settle_steps`` consecutive steps."""
        return self._settled >= self.settle_steps

    @property
    def desired_area_px(self):
        """The target's image area at grasp distance (pixels)."""
        return self._servo.desired_area_px

    @property
    def grasp_depth(self):
        """The grasp distance (m)."""
        return self._servo.desired_depth

    def set_desired(self, desired_area_px, grasp_depth):
        """Change the grasp area and depth (restarts the convergence count)."""
        self._servo.set_desired(float(desired_area_px), float(grasp_depth))
        self._settled = 0

    def reset(self):
        """Forget the step and convergence counts (a new approach)."""
        self._steps = 0
        self._settled = 0

    def measure(self, mask):
        """The target's moments without servoing: ``_visp_servo.Measurement`` (ViSP's alpha sign)."""
        return self._servo.measure(mask)

    def step(self, mask, depth=None):
        """One servo step on the target's mask (the wrist is held: no rotation).

        Args:
            mask: HxW bool or uint8 mask of the target alone.
            depth: a measured object depth (m) for ViSP's interaction matrix; None uses the
                depth estimated from the area.

        Returns:
            ServoCommand with the capped twist.

        Raises:
            ValueError: a mask of the wrong dtype or shape, or one with no target in it.
            RuntimeError: ViSP failed or returned a non-finite twist (send no motion).
        """
        result = self._servo.step(mask, depth=depth)
        self._steps += 1
        error_vector = np.asarray(result.error, dtype=float)
        within = float(np.linalg.norm(error_vector)) < self.position_tolerance
        self._settled = self._settled + 1 if within else 0
        raw = np.asarray(result.twist, dtype=float)
        features = result.features
        return ServoCommand(
            twist=cap_twist(raw, self.max_linear, self.max_angular),
            error=float(result.error_norm),
            converged=self.converged,
            error_vector=error_vector,
            raw_twist=raw,
            object_angle=wrap_axial(-features.alpha),
            area_px=float(features.area_px),
            centroid=(float(features.u), float(features.v)),
            depth_estimate=float(features.an),
            steps=self._steps,
        )
