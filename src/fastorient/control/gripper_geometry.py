"""How far the camera may go along its optical axis before the gripper meets the table.

The arm knows the table plane (a parameter of the set-up, in the world frame) and its own
gripper's shape; with the camera's pose from tf that bounds the final straight approach, on a
real arm as in the simulator. The gripper's numbers come from the robot model
(:mod:`fastorient.sim.urdf_model`, the one home of the gripper's dimensions).
"""
from __future__ import annotations

import math

import numpy as np

from fastorient.sim import urdf_model


def gripper_corners(finger_opening: float) -> np.ndarray:
    """Corners (Nx3) of the fingers and the palm in the camera's optical frame (m).

    ``finger_opening`` is one finger's travel from the centre (m; half the gap). The camera sits
    CAMERA_Z along the tool's z; its x is the fingers' closing direction.
    """
    u = urdf_model
    cam = u.CAMERA_Z
    outer = finger_opening + u.FINGER_THICKNESS
    xs = np.array([-outer, -finger_opening, finger_opening, outer])
    ys = np.array([-u.FINGER_WIDTH / 2, u.FINGER_WIDTH / 2])
    zs = np.array([u.PALM_Z, u.PALM_Z + u.FINGER_LENGTH]) - cam
    fingers = np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), axis=-1).reshape(-1, 3)
    palm_half_x = u.FINGER_TRAVEL + u.FINGER_THICKNESS + 0.01
    palm = np.stack(np.meshgrid([-palm_half_x, palm_half_x], [-0.035, 0.035], np.array([0.02, 0.08]) - cam,
                                indexing="ij"), axis=-1).reshape(-1, 3)
    return np.vstack([fingers, palm])


def insert_limit(position, rotation, surface_z: float, finger_opening: float = urdf_model.FINGER_TRAVEL,
                 margin: float = 0.002) -> float:
    """Travel (m) along the optical axis before a gripper corner comes within ``margin`` of the table.

    Args:
        position, rotation: the camera's world pose (optical frame; world-from-camera 3x3).
        surface_z: the table top's height (world, m).
        finger_opening: one finger's travel from the centre (m).
        margin: clearance kept above the table (m). The fingertips must reach below the middle
            of a lying pen (5.5 mm) and below the top of a spoon's handle (3.6 mm).

    Returns:
        The travel (m, >= 0); inf when the optical axis does not point down.
    """
    rot = np.asarray(rotation, dtype=float)
    pts = np.asarray(position, dtype=float) + gripper_corners(finger_opening) @ rot.T
    down = -float(rot[2, 2])  # how fast the points sink per metre of travel
    if down <= 1e-6:
        return math.inf
    clearance = pts[:, 2] - (float(surface_z) + margin)
    return max(0.0, float(clearance.min()) / down)


__all__ = ["gripper_corners", "insert_limit"]
