"""SimWorld's scripted motions: position-controlled moves planned with inverse kinematics.

These are the simulator's own motions (a mixin of :class:`fastorient.sim.world.SimWorld`): the
scene set-up's teleport to the approach start, the evaluation's scripted approach along the
approach line (the paper's 35 -> 20 cm), and the blocking gripper and lift helpers the simulation
tests use. The grasp itself never calls them: it moves through the robot interface (joint
velocities from the arm bridge, the gripper action; :mod:`fastorient.sim.driver`).
"""
from __future__ import annotations

import math

import numpy as np

from fastorient.sim import urdf_model
from fastorient.sim.physics import TIME_STEP
from fastorient.sim.robot import HOME_Q, rot_to_quat, rotation_error
from fastorient.sim.scene import TABLE

# IK seeds that lead to an elbow-up arm for each kind of approach (tried in order).
_IK_SEEDS = (
    HOME_Q,
    (0.33, -1.36, -2.28, -0.57, 1.41, 0.29),
    (0.8, -1.43, -2.84, -2.01, -0.77, 3.14),
    (0.45, -1.72, -2.54, -2.02, -1.12, -3.14),
)
_CLEARANCE = 0.07  # lowest elbow/wrist/tool frame above the table at the approach start (m)
_STILL_SPEED = 0.02  # rad/s: every arm joint slower than this is an arm at rest
_PROGRESS = 1e-3     # rad: what a stalled arm (see _wait_arm) no longer gains on its target


class ScriptedMotion:
    """Scripted moves of the arm and the gripper (needs SimWorld's robot, approach, step)."""

    def joint_states(self) -> dict[str, tuple[float, float, float]]:
        """name -> (position, velocity, effort) of the six arm and two finger joints."""
        self._require_scene()
        return self.robot.joint_states()

    def _wait_arm(self, timeout: float, tol: float = 2e-3, stall_time: float | None = None) -> bool:
        """Step until the arm is at its target and still (True), or ``timeout`` s pass (False).

        With ``stall_time``, also give up (False) once the arm, short of the target, has not come
        :data:`_PROGRESS` closer to it for that long: it is blocked (fingertips on the table,
        pushing the object), still or creeping.
        """
        stall_steps = math.inf if stall_time is None else max(1, int(round(stall_time / TIME_STEP)))
        best, since = math.inf, 0
        for _ in range(int(timeout / TIME_STEP)):
            err = float(np.max(np.abs(self.robot.arm_q() - self.robot.arm_target)))
            if err < tol and np.max(np.abs(self.robot.arm_qd())) < _STILL_SPEED:
                return True
            if err < tol or err < best - _PROGRESS:
                best, since = min(best, err), 0
            else:
                since += 1
                if since >= stall_steps:
                    return False
            self.step(1)
        return False

    def _ik(self, position, rotation, seeds=None) -> np.ndarray | None:
        seeds = [self.robot.arm_q()] if seeds is None else seeds
        for seed in seeds:
            q = self.robot.inverse(position, rotation, q_seed=seed)
            if q is not None:
                return q
        return None

    def move_to_approach_start(self) -> None:
        """Teleport the arm so the camera is at the approach's start, fingers open (set-up).

        Of the IK solutions from a few known seeds (then, if none is clear, from seeded random
        ones), the one closest to the home pose whose elbow and wrist stay above the table wins.
        """
        self._require_scene()
        rot = self.approach.camera_rotation()
        pos = self.approach.camera_position(0.0)
        home = np.array(HOME_Q)
        rng = np.random.default_rng(12345)
        seeds = [np.array(s) for s in _IK_SEEDS]
        best = None
        for batch in (seeds, [rng.uniform(-math.pi, math.pi, 6) for _ in range(40)]):
            for seed in batch:
                q = self.robot.inverse(pos, rot, q_seed=seed)
                if q is None:
                    continue
                q = (q + math.pi) % (2 * math.pi) - math.pi  # same pose, joints in [-pi, pi)
                if self.robot.lowest_link_height(q) < TABLE.top_z + _CLEARANCE:
                    continue
                cost = float(np.sum(((q - home + math.pi) % (2 * math.pi) - math.pi) ** 2))
                if best is None or cost < best[0]:
                    best = (cost, q)
            if best is not None:
                break
        if best is None:
            raise RuntimeError(f"approach start of {self.approach.name!r} is out of reach")
        self.robot.reset_arm(best[1])
        self.robot.reset_fingers(urdf_model.FINGER_TRAVEL)
        self._frame_cache = None

    def move_camera_linear(self, position, rotation=None, speed: float = 0.15,
                           timeout: float = 10.0, stall_time: float | None = None) -> bool:
        """Move the camera in a straight line to ``position`` (keeping or slerping to ``rotation``).

        Returns False (and holds where it is) when a waypoint is out of reach or time runs out,
        or, with ``stall_time`` (s), when the arm has come no closer to the end for that long
        (blocked; see :meth:`_wait_arm`).
        """
        self._require_scene()
        start = self.camera_pose()
        target = np.asarray(position, dtype=float)
        rot1 = start.rotation if rotation is None else np.asarray(rotation, dtype=float)
        q0, q1 = start.quaternion, rot_to_quat(rot1)
        dist = float(np.linalg.norm(target - start.position))
        turn = rotation_error(start.rotation, rot1)
        duration = max(dist / speed, turn / math.radians(90), 0.05)
        n = max(1, int(duration / TIME_STEP / 4))
        for k in range(1, n + 1):
            s = k / n
            quat = self.bullet.getQuaternionSlerp(q0, q1, s)
            rot = np.array(self.bullet.getMatrixFromQuaternion(quat)).reshape(3, 3)
            q = self._ik(start.position + s * (target - start.position), rot,
                         seeds=[self.robot.arm_target])
            if q is None:
                self.robot.set_arm_target(self.robot.arm_q())
                return False
            self.robot.set_arm_target(q)
            self.step(4)
        return self._wait_arm(timeout, stall_time=stall_time)

    def move_along_approach(self, fraction: float, speed: float = 0.15,
                            timeout: float = 10.0) -> bool:
        """Move the camera along the approach line to ``fraction`` (0 = 0.35 m, 1 = 0.20 m).

        The current wrist rotation is kept. Returns True when the pose is reached.
        """
        self._require_scene()
        if not math.isfinite(fraction):
            raise ValueError(f"fraction must be finite, got {fraction!r}")
        return self.move_camera_linear(self.approach.camera_position(float(fraction)),
                                       speed=speed, timeout=timeout)

    def wrist_angle(self) -> float:
        """The wrist_3 joint angle (rad)."""
        self._require_scene()
        return float(self.robot.arm_q()[5])

    def set_wrist_angle(self, angle: float, wait: bool = True, timeout: float = 5.0,
                        stall_time: float | None = None) -> bool:
        """Turn wrist_3 to ``angle`` (rad, clipped to its limits) at up to its velocity limit.

        With ``wait``, False when it is not there within ``timeout`` s, or (``stall_time``) when
        the arm has come no closer to it for that long (a finger jammed on the table)."""
        self._require_scene()
        if not math.isfinite(angle):
            raise ValueError(f"wrist angle must be finite, got {angle!r}")
        q = self.robot.arm_target.copy()
        q[5] = angle
        self.robot.set_arm_target(q)
        return self._wait_arm(timeout, stall_time=stall_time) if wait else True

    def open_gripper(self, wait: bool = True, timeout: float = 1.5) -> bool:
        """Open both fingers fully."""
        self._require_scene()
        self.robot.set_finger_target(urdf_model.FINGER_TRAVEL)
        if not wait:
            return True
        for _ in range(int(timeout / TIME_STEP)):
            if np.all(self.robot.finger_q() > urdf_model.FINGER_TRAVEL - 1e-3):
                return True
            self.step(1)
        return False

    def close_gripper(self, wait: bool = True, force: float = urdf_model.FINGER_FORCE,
                      timeout: float = 2.0) -> bool:
        """Close both fingers with a force limit; True if they stopped on the object (held)."""
        self._require_scene()
        self.robot.set_finger_target(0.0, force=force)
        if not wait:
            return True
        still = 0
        for _ in range(int(timeout / TIME_STEP)):
            self.step(1)
            speeds = [s[1] for s in self.bullet.getJointStates(self.robot.id,
                                                               self.robot.body.fingers)]
            still = still + 1 if max(abs(v) for v in speeds) < 1e-3 else 0
            if still > 24 or np.all(self.robot.finger_q() < 1e-3):
                break
        self.step(24)
        return self.is_held()

    def lift(self, dz: float = 0.10, speed: float = 0.10, timeout: float = 10.0) -> bool:
        """Raise the gripper straight up by ``dz`` (m) keeping its orientation and grip."""
        self._require_scene()
        if not math.isfinite(dz):
            raise ValueError(f"dz must be finite, got {dz!r}")
        pose = self.camera_pose()
        ok = self.move_camera_linear(pose.position + np.array([0.0, 0.0, dz]), speed=speed,
                                     timeout=timeout)
        self.step(24)
        return ok
