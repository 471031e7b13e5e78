"""sim_node's request checks and message numbers, kept free of rospy so they are unit-tested.

- :func:`check_motion` -- a ``SimMotion`` request: only the evaluation's scripted approach
  (REACH with a fraction of the approach line) is carried out; the grasp itself moves through
  the robot interface (``joint_group_vel_controller/command``, ``gripper_controller/gripper_cmd``),
  so every other kind is refused with a message that says so;
- :func:`pinhole_matrices` -- CameraInfo's K, D, R, P;
- :func:`rot_to_quaternion`, :func:`quaternion_to_rot` -- tf numbers (the static
  world -> base_link; grasp_supervisor_node uses them too).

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


def quaternion_to_rot(quat):
    """3x3 rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = (float(v) for v in quat)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def rot_to_quaternion(rot):
    """(x, y, z, w) of a 3x3 rotation matrix (Shepperd's method, w >= 0)."""
    m = np.asarray(rot, dtype=float).reshape(3, 3)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s)
    else:
        i = int(np.argmax([m[0, 0], m[1, 1], m[2, 2]]))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1e-12, 1.0 + m[i, i] - m[j, j] - m[k, k]))
        v = [0.0, 0.0, 0.0]
        v[i] = 0.25 * s
        v[j] = (m[j, i] + m[i, j]) / s
        v[k] = (m[k, i] + m[i, k]) / s
        q = (v[0], v[1], v[2], (m[k, j] - m[j, k]) / s)
    q = np.array(q)
    q /= np.linalg.norm(q)
    if q[3] < 0:
        q = -q
    return tuple(float(x) for x in q)


def pinhole_matrices(k):
    """CameraInfo's (K, D, R, P) for an ideal pinhole camera with intrinsics ``k`` (3x3)."""
    k = np.asarray(k, dtype=float).reshape(3, 3)
    if not (np.all(np.isfinite(k)) and k[0, 0] > 0 and k[1, 1] > 0):
        raise ValueError(f"bad intrinsics {k.tolist()}")
    p = np.zeros((3, 4))
    p[:, :3] = k
    return (k.reshape(-1).tolist(), [0.0] * 5, np.eye(3).reshape(-1).tolist(), p.reshape(-1).tolist())
