"""The UR10 with its two-finger gripper and wrist camera, in one PyBullet client.

:class:`UR10` loads ``urdf/ur10_gripper.urdf`` (regenerated into the cache from
:mod:`fastorient.sim.urdf_model` if the file is missing, e.g. in an installed copy) and offers:

- joint-space control within the UR10's velocity and effort limits (position control), teleport
  (``reset_arm``) for scene set-up;
- inverse kinematics with ``calculateInverseKinematics`` run in a private kinematic client
  (a second DIRECT ``BulletClient`` with the same robot, owned by the UR10), so that the
  iterations never move the simulated arm; forward kinematics and the Jacobian
  (``calculateJacobian``) of any link;
- the gripper: both prismatic fingers driven with the same target and force limit, plus a gear
  constraint that keeps them symmetric (PyBullet ignores URDF mimic tags);
- the poses of the camera's optical frame (``urdf_model.CAMERA_OPTICAL_FRAME``,
  ``wrist_camera_optical_frame``) and ``tcp_link``.

Every PyBullet call goes through a ``pybullet_utils.bullet_client.BulletClient`` (the world's,
passed in, or the twin's own); nothing uses PyBullet's global client.
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
from fastorient.sim.bullet import BulletClient, pybullet as p

from fastorient.sim import urdf_model
from fastorient.sim.backgrounds import cache_dir
from fastorient.sim.native_output import native_stdout_to_stderr

ARM_JOINTS = urdf_model.ARM_JOINTS
FINGER_JOINTS = urdf_model.FINGER_JOINTS

#: A comfortable elbow-up configuration reaching forward (world +x with the base yawed by pi).
HOME_Q = (0.0, -1.9, -1.6, -1.2, 1.5708, 0.0)


def urdf_path() -> Path:
    """The robot's URDF: $FASTORIENT_URDF, the repository's urdf/, or a generated cached copy."""
    env = os.environ.get("FASTORIENT_URDF")
    if env:
        return Path(env)
    repo = Path(__file__).resolve().parents[3] / "urdf" / "ur10_gripper.urdf"
    if repo.exists():
        return repo
    cached = cache_dir() / "ur10_gripper.urdf"
    if not cached.exists():
        urdf_model.write_urdf(cached)
    return cached


def rot_to_quat(rot: np.ndarray) -> tuple[float, float, float, float]:
    """3x3 rotation matrix to a PyBullet quaternion (x, y, z, w)."""
    m = np.asarray(rot, dtype=float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x, y, z = 0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        w, x, y, z = (m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        w, x, y, z = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        w, x, y, z = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s
    return (x, y, z, w)


def rotation_error(r_a: np.ndarray, r_b: np.ndarray) -> float:
    """Angle (rad) of the rotation between two 3x3 rotations."""
    c = (np.trace(np.asarray(r_a).T @ np.asarray(r_b)) - 1) / 2
    return math.acos(max(-1.0, min(1.0, c)))


class _Body:
    """Joint and link indices of one loaded copy of the robot."""

    def __init__(self, bullet: BulletClient, base_pos, base_quat, path: Path):
        self.bullet = bullet
        flags = p.URDF_USE_INERTIA_FROM_FILE | p.URDF_ENABLE_CACHED_GRAPHICS_SHAPES
        self.id = bullet.loadURDF(str(path), base_pos, base_quat, useFixedBase=True, flags=flags)
        self.joint = {}
        self.link = {"base_link": -1}
        self.movable = []
        for j in range(self.bullet.getNumJoints(self.id)):
            info = self.bullet.getJointInfo(self.id, j)
            self.joint[info[1].decode()] = j
            self.link[info[12].decode()] = j
            if info[2] != p.JOINT_FIXED:
                self.movable.append(j)
        self.arm = [self.joint[n] for n in ARM_JOINTS]
        self.fingers = [self.joint[n] for n in FINGER_JOINTS]

    def set_q(self, q_arm, q_fingers=None):
        for j, v in zip(self.arm, q_arm):
            self.bullet.resetJointState(self.id, j, float(v), 0.0)
        if q_fingers is not None:
            for j, v in zip(self.fingers, q_fingers):
                self.bullet.resetJointState(self.id, j, float(v), 0.0)

    def link_pose(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        state = self.bullet.getLinkState(self.id, self.link[link], computeForwardKinematics=True)
        rot = np.array(self.bullet.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        return np.array(state[4]), rot


class UR10:
    """The UR10 + gripper + camera in a client, with a private kinematic twin for IK.

    Args:
        bullet: the simulation's ``BulletClient`` (the world's; the UR10 never disconnects it).
        base_position: world position of ``base_link``.
        base_yaw: world yaw of ``base_link`` (rad).
    """

    def __init__(self, bullet: BulletClient, base_position=(0.0, 0.0, 0.0),
                 base_yaw: float = 0.0):
        self.bullet = bullet
        path = urdf_path()
        self.base_position = np.array(base_position, dtype=float)
        self.base_quat = self.bullet.getQuaternionFromEuler((0.0, 0.0, base_yaw))
        self.body = _Body(bullet, base_position, self.base_quat, path)
        self.id = self.body.id
        with native_stdout_to_stderr():  # PyBullet echoes the connect options ("argv[0]=") on fd 1
            self._kin_bullet: BulletClient | None = BulletClient(connection_mode=p.DIRECT)
        self._kin = _Body(self._kin_bullet, base_position, self.base_quat, path)
        limits = [urdf_model.JOINT_LIMITS[n] for n in ARM_JOINTS]
        self.lower = np.array([l[0] for l in limits])
        self.upper = np.array([l[1] for l in limits])
        self.max_velocity = np.array([l[2] for l in limits])
        self.max_effort = np.array([l[3] for l in limits])
        for j in self.body.fingers:
            self.bullet.changeDynamics(self.id, j, lateralFriction=1.5, spinningFriction=0.02)
        # Keep the fingers symmetric: q_left = q_right (both open positive).
        left, right = self.body.fingers
        self._gear = self.bullet.createConstraint(self.id, left, self.id, right, p.JOINT_GEAR,
                                                  [1, 0, 0], [0, 0, 0], [0, 0, 0])
        self.bullet.changeConstraint(self._gear, gearRatio=-1, erp=0.2, maxForce=200)
        self.arm_target = np.array(HOME_Q, dtype=float)
        self.finger_target = urdf_model.FINGER_TRAVEL
        self.reset_arm(HOME_Q)
        self.reset_fingers(urdf_model.FINGER_TRAVEL)

    # ----------------------------------------------------------------- state
    def close(self) -> None:
        """Disconnect the kinematic twin (the simulation client belongs to the world)."""
        if self._kin_bullet is not None and self._kin_bullet.isConnected():
            self._kin_bullet.disconnect()
        self._kin_bullet = None

    def arm_q(self) -> np.ndarray:
        """The six arm joint positions (rad)."""
        return np.array([s[0] for s in self.bullet.getJointStates(self.id, self.body.arm)])

    def arm_qd(self) -> np.ndarray:
        """The six arm joint velocities (rad/s)."""
        return np.array([s[1] for s in self.bullet.getJointStates(self.id, self.body.arm)])

    def finger_q(self) -> np.ndarray:
        """The two finger opening positions (m; 0 closed)."""
        return np.array([s[0] for s in self.bullet.getJointStates(self.id, self.body.fingers)])

    def joint_states(self) -> dict[str, tuple[float, float, float]]:
        """name -> (position, velocity, applied effort) for the eight movable joints."""
        names = list(ARM_JOINTS) + list(FINGER_JOINTS)
        idx = self.body.arm + self.body.fingers
        states = self.bullet.getJointStates(self.id, idx)
        return {n: (s[0], s[1], s[3]) for n, s in zip(names, states)}

    def link_pose(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        """World (position, 3x3 rotation) of a URDF link frame."""
        return self.body.link_pose(link)

    def camera_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """World pose of the camera optical frame (z forward, x right, y down)."""
        return self.body.link_pose(urdf_model.CAMERA_OPTICAL_FRAME)

    # --------------------------------------------------------------- control
    def reset_arm(self, q) -> None:
        """Teleport the arm to ``q`` and hold it there (scene set-up only)."""
        q = np.asarray(q, dtype=float)
        self.body.set_q(q)
        self.set_arm_target(q)

    def reset_fingers(self, opening: float) -> None:
        """Teleport both fingers to ``opening`` (m) and hold."""
        for j in self.body.fingers:
            self.bullet.resetJointState(self.id, j, opening, 0.0)
        self.set_finger_target(opening)

    def set_arm_target(self, q, speed_scale: float = 1.0) -> None:
        """Position-control the arm toward ``q`` within its velocity and effort limits."""
        q = np.clip(np.asarray(q, dtype=float), self.lower, self.upper)
        self.arm_target = q
        for j, target, vmax, effort in zip(self.body.arm, q, self.max_velocity, self.max_effort):
            self.bullet.setJointMotorControl2(self.id, j, p.POSITION_CONTROL,
                                              targetPosition=float(target), force=float(effort),
                                              maxVelocity=float(vmax * speed_scale),
                                              positionGain=0.2, velocityGain=1.0)

    def set_arm_velocity(self, qd) -> None:
        """Velocity-control the arm (rad/s, clipped to the velocity limits)."""
        qd = np.clip(np.asarray(qd, dtype=float), -self.max_velocity, self.max_velocity)
        self.bullet.setJointMotorControlArray(self.id, self.body.arm, p.VELOCITY_CONTROL,
                                              targetVelocities=qd.tolist(),
                                              forces=self.max_effort.tolist())

    def set_finger_target(self, opening: float, force: float = urdf_model.FINGER_FORCE) -> None:
        """Drive both fingers toward ``opening`` (m, clipped to 0..travel) with a force limit."""
        opening = float(np.clip(opening, 0.0, urdf_model.FINGER_TRAVEL))
        self.finger_target = opening
        for j in self.body.fingers:
            self.bullet.setJointMotorControl2(self.id, j, p.POSITION_CONTROL,
                                              targetPosition=opening, force=force,
                                              maxVelocity=urdf_model.FINGER_SPEED, positionGain=0.3)

    # ------------------------------------------------------------ kinematics
    def forward(self, q, link: str = urdf_model.CAMERA_OPTICAL_FRAME,
                ) -> tuple[np.ndarray, np.ndarray]:
        """Forward kinematics of ``link`` at arm joints ``q`` (in the kinematic twin)."""
        self._kin.set_q(q)
        return self._kin.link_pose(link)

    def inverse(self, position, rotation, q_seed=None,
                link: str = urdf_model.CAMERA_OPTICAL_FRAME, tol_pos: float = 5e-4,
                tol_rot: float = math.radians(0.3)) -> np.ndarray | None:
        """Arm joints placing ``link`` at (position, rotation), near ``q_seed``; None if unreachable.

        ``calculateInverseKinematics`` starts from the twin's current state, so the call is
        repeated from its own answer until the pose error is within tolerance.
        """
        q = np.array(self.arm_q() if q_seed is None else q_seed, dtype=float)
        quat = rot_to_quat(rotation)
        pos = np.asarray(position, dtype=float)
        # The nullspace variant (with limits and rest poses) converges badly on this arm; the
        # plain damped least squares from the seed stays near it, and the limits are checked.
        for _ in range(12):
            self._kin.set_q(q)
            sol = self._kin.bullet.calculateInverseKinematics(
                self._kin.id, self._kin.link[link], pos.tolist(), list(quat),
                maxNumIterations=200, residualThreshold=1e-7)
            q = np.array(sol[:6])
            got_pos, got_rot = self.forward(q, link)
            if (np.linalg.norm(got_pos - pos) < tol_pos
                    and rotation_error(got_rot, rotation) < tol_rot):
                if np.all(q >= self.lower) and np.all(q <= self.upper):
                    return q
                return None
        return None

    def lowest_link_height(self, q) -> float:
        """Lowest z of the elbow, wrist and tool frames at ``q`` (to keep clear of the table)."""
        self._kin.set_q(q)
        names = ("forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link", "tool0")
        return min(float(self._kin.link_pose(n)[0][2]) for n in names)

    def jacobian(self, link: str = urdf_model.CAMERA_OPTICAL_FRAME) -> np.ndarray:
        """6x6 world-frame Jacobian [linear; angular] of ``link`` at the current arm joints."""
        states = self.bullet.getJointStates(self.id, self.body.movable)
        q_all = [s[0] for s in states]
        zeros = [0.0] * len(q_all)
        lin, ang = self.bullet.calculateJacobian(self.id, self.body.link[link], [0.0, 0.0, 0.0],
                                                 q_all, zeros, zeros)
        cols = [self.body.movable.index(j) for j in self.body.arm]
        return np.vstack([np.array(lin)[:, cols], np.array(ang)[:, cols]])
