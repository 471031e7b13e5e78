"""sim_node's request checks and message numbers, kept free of rospy so they are unit-tested.

- :func:`check_motion` -- a ``SimMotion`` request: only the evaluation's scripted approach
  (REACH with a fraction of the approach line) is carried out; the grasp itself moves through
  the robot interface (``joint_group_vel_controller/command``, ``gripper_controller/gripper_cmd``),
  so every other kind is refused with a message that says so;
- :func:`pinhole_matrices` -- CameraInfo's K, D, R, P.

The velocity and gripper commands are checked by the driver itself
(:class:`fastorient.sim.driver.SimDriver`), as a real driver checks what it is sent.
"""
from __future__ import annotations

import math

import numpy as np

#: The one SimMotion kind sim_node carries out.
REACH = "REACH"
#: What every other kind is told.
ROBOT_INTERFACE = ("the grasp moves through the robot interface (joint_group_vel_controller/command, "
                   "gripper_controller/gripper_cmd)")


class CommandRejected(ValueError):
    """A request sim_node will not carry out; the message says why."""


def check_motion(kind, value) -> float:
    """The approach fraction of a ``SimMotion`` request, or CommandRejected.

    Args:
        kind: "REACH" (case-insensitive, surrounding blanks ignored).
        value: the fraction of the approach line, 0 (0.35 m from the object) .. 1 (0.20 m).
    """
    kind = str(kind).strip().upper()
    if kind != REACH:
        raise CommandRejected(f"motion {kind!r} is not carried out by the simulator: only REACH "
                              f"(the evaluation's scripted approach); {ROBOT_INTERFACE}")
    value = float(value)
    if not (math.isfinite(value) and 0.0 <= value <= 1.0):
        raise CommandRejected(f"REACH value is a fraction of the approach line in [0, 1], got {value!r}")
    return value


def pinhole_matrices(k):
    """CameraInfo's (K, D, R, P) for an ideal pinhole camera with intrinsics ``k`` (3x3)."""
    k = np.asarray(k, dtype=float).reshape(3, 3)
    if not (np.all(np.isfinite(k)) and k[0, 0] > 0 and k[1, 1] > 0):
        raise ValueError(f"bad intrinsics {k.tolist()}")
    p = np.zeros((3, 4))
    p[:, :3] = k
    return (k.reshape(-1).tolist(), [0.0] * 5, np.eye(3).reshape(-1).tolist(), p.reshape(-1).tolist())
