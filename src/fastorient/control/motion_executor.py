"""The grasp supervisor's commands carried out through the robot interface, closed-loop on the pose.

:class:`MotionExecutor` is what runs between :class:`~fastorient.control.supervisor.GraspSupervisor`
and the robot, in the ROS node and in the lock-step evaluation alike. On every control tick it
gets the supervisor's :class:`~fastorient.control.supervisor.Command` and the robot's state (the
camera's world pose from tf, wrist_3's angle from joint_states, the gripper action's last result)
and returns an :class:`Actuation`: a camera twist for the arm bridge, a wrist_3 target, a gripper
goal. No inverse kinematics and no simulator: a Cartesian move is a proportional twist toward
the target pose, capped, recomputed from the measured pose each tick, so it ends where tf says
the camera is, on any arm behind the bridge.

Discrete motions report back through ``done_seq`` / ``failed_seq`` (the supervisor's
``Observation`` fields): a Cartesian move is done when the camera is within tolerance of its
target; it fails when it makes no progress for ``stall_time`` (a joint limit, the bridge's
workspace box, a singularity) or takes longer than ``move_timeout`` -- except a BACKOFF, which
only has to get farther from the object (where the arm goes no farther it is done), and the
final approach (INSERT), which is done where something blocks the fingers for
``insert_stall_time``: the gripper closes there instead of pushing on. A wrist rotation is done
when wrist_3 is within ``wrist_tolerance``; a gripper goal when its result arrives.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import cv2
import numpy as np

from fastorient.control.supervisor.types import CARTESIAN_KINDS, Command, CommandKind, GripperState
from fastorient.sim import urdf_model

#: The gripper's gap when fully open (m).
OPEN_GAP = 2 * urdf_model.FINGER_TRAVEL


@dataclass(frozen=True)
class MotionConfig:
    """The executor's knobs.

    Attributes:
        gain: proportional gain of Cartesian moves (1/s), on the position and on the rotation.
        max_angular: rotation speed cap of Cartesian moves (rad/s).
        position_tolerance: a move is done within this distance of its target (m) ...
        rotation_tolerance: ... and this angle (rad).
        stall_time: a move that got no closer by ``stall_progress`` for this long fails (s),
            unless it stopped within ``near_tolerance`` and ``near_rotation`` of its target (a
            held load, the joints' friction): then it is done there.
        stall_progress: see ``stall_time`` (m; rotations count at 0.1 m per rad).
        insert_stall_time: the final approach that got no closer for this long is blocked (the
            fingers are on the object or the table): it ends there, done, and the gripper closes,
            rather than pushing on (s).
        tick_gap: ticks further apart than this (s) left the arm without a twist in between
            (the arm bridge holds one only for its twist_timeout): the stall clock does not
            count the gap, so a control loop that was held up (a long decision, a loaded
            machine) does not fail a move that it was not driving.
        move_timeout: a Cartesian move fails after this long (s).
        wrist_tolerance: a wrist rotation is done within this of its target (rad; above the arm
            bridge's own wrist_tolerance, where it stops turning).
        wrist_timeout: a wrist rotation fails after this long (s).
        gripper_timeout: a gripper goal without a result after this long fails (s).
        close_effort: max_effort of the closing goal (N; 0 = the gripper driver's default).
        open_gap: the opening goal's gap (m).
    """

    gain: float = 3.0
    max_angular: float = 0.8
    position_tolerance: float = 0.002
    rotation_tolerance: float = math.radians(0.5)
    stall_time: float = 1.5
    stall_progress: float = 0.002
    insert_stall_time: float = 0.4
    near_tolerance: float = 0.01
    near_rotation: float = math.radians(2.0)
    tick_gap: float = 0.25
    move_timeout: float = 20.0
    wrist_tolerance: float = 0.015
    wrist_timeout: float = 8.0
    gripper_timeout: float = 5.0
    close_effort: float = 0.0
    open_gap: float = OPEN_GAP

    def __post_init__(self):
        for name in ("gain", "max_angular", "position_tolerance", "rotation_tolerance", "stall_time",
                     "stall_progress", "insert_stall_time", "near_tolerance", "near_rotation",
                     "tick_gap", "move_timeout", "wrist_tolerance", "wrist_timeout",
                     "gripper_timeout", "open_gap"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"MotionConfig.{name} must be a finite number > 0, got {value!r}")
        if not (math.isfinite(self.close_effort) and self.close_effort >= 0):
            raise ValueError(f"MotionConfig.close_effort must be >= 0, got {self.close_effort!r}")


@dataclass
class Actuation:
    """What to send to the robot interface this tick.

    Attributes:
        twist: (6,) camera twist for the arm bridge (optical frame; zeros = hold still).
        wrist_target: a wrist_3 target to send (rad), or None (nothing new).
        gripper_goal: (gap m, max_effort N, seq) of a new gripper goal to send, or None; its
            result comes back as a GripperState with that ``seq``.
        stop: stop everything (zero twist, cancel the wrist target and any gripper goal).
    """

    twist: np.ndarray = field(default_factory=lambda: np.zeros(6))
    wrist_target: Optional[float] = None
    gripper_goal: Optional[tuple] = None
    stop: bool = False


def pose_error(position, rotation, target_position, target_rotation) -> tuple[np.ndarray, np.ndarray]:
    """(position error (3,), rotation error as a world rotation vector (3,)) from the pose to the target."""
    dp = np.asarray(target_position, dtype=float) - np.asarray(position, dtype=float)
    r_err = np.asarray(target_rotation, dtype=float) @ np.asarray(rotation, dtype=float).T
    rvec, _ = cv2.Rodrigues(r_err)
    return dp, rvec.reshape(3)


def cartesian_twist(position, rotation, target_position, target_rotation, max_linear: float,
                    gain: float, max_angular: float) -> np.ndarray:
    """The camera-frame twist that moves the camera straight toward the target pose (capped)."""
    dp, dr = pose_error(position, rotation, target_position, target_rotation)
    v = gain * dp
    w = gain * dr
    nv, nw = float(np.linalg.norm(v)), float(np.linalg.norm(w))
    if nv > max_linear:
        v *= max_linear / nv
    if nw > max_angular:
        w *= max_angular / nw
    rot_t = np.asarray(rotation, dtype=float).T
    return np.concatenate([rot_t @ v, rot_t @ w])


class MotionExecutor:
    """Turns supervisor commands into twists, wrist targets and gripper goals, tick by tick."""

    def __init__(self, config: Optional[MotionConfig] = None):
        self.config = config or MotionConfig()
        self.done_seq = -1
        self.failed_seq = -1
        self.gripper: Optional[GripperState] = None   # the last gripper result
        self.message = ""
        self._active: Optional[Command] = None
        self._t0 = 0.0
        self._best = math.inf
        self._best_t = 0.0
        self._t_tick: Optional[float] = None   # the running move's last tick

    def _finish(self, ok: bool, message: str) -> None:
        if ok:
            self.done_seq = self._active.seq
        else:
            self.failed_seq = self._active.seq
        self.message = message
        self._active = None

    def fail(self, message: str) -> None:
        """End the running motion as failed (the robot interface refused it)."""
        if self._active is not None:
            self._finish(False, message)

    def step(self, cmd: Command, t: float, camera_position=None, camera_rotation=None,
             wrist_angle: Optional[float] = None, gripper_result: Optional[GripperState] = None) -> Actuation:
        """One control tick.

        Args:
            cmd: the supervisor's newest command.
            t: now (s), the supervisor's clock.
            camera_position, camera_rotation: the camera's world pose from tf (None = unknown).
            wrist_angle: wrist_3 now (rad) or None.
            gripper_result: the gripper's newest result; one whose ``seq`` is the running
                gripper goal's ends it.
        """
        act = Actuation()
        if cmd.kind == CommandKind.STOP:
            self._active = None
            act.stop = True
            return act
        if cmd.kind == CommandKind.TWIST:
            self._active = None
            act.twist = np.asarray(cmd.twist, dtype=float)
            if not np.all(np.isfinite(act.twist)):  # never motion from bad numbers
                act.twist = np.zeros(6)
            return act
        if cmd.seq > max(self.done_seq, self.failed_seq) and cmd.kind not in (CommandKind.HOLD,) \
                and (self._active is None or self._active.seq != cmd.seq):
            self._start(cmd, t, act)
        if self._active is None:
            return act
        a = self._active
        c = self.config
        if a.kind in CARTESIAN_KINDS:
            self._cartesian(a, t, camera_position, camera_rotation, act)
        elif a.kind == CommandKind.ROTATE_WRIST:
            if wrist_angle is not None and math.isfinite(wrist_angle) \
                    and abs(wrist_angle - a.wrist_angle) < c.wrist_tolerance:
                self._finish(True, "wrist turned")
            elif t - self._t0 > c.wrist_timeout:
                self._finish(False, f"wrist not at its target after {c.wrist_timeout:g} s")
            else:
                # Sent again on every tick: the bridge drops its target when it stops (a
                # joint_states or twist watchdog), and a one-shot target would then be lost.
                act.wrist_target = float(a.wrist_angle)
        else:  # a gripper goal
            if gripper_result is not None and gripper_result.seq == a.seq:
                self.gripper = gripper_result
                self._finish(True, "gripper done")
            elif t - self._t0 > c.gripper_timeout:
                self._finish(False, f"no gripper result after {c.gripper_timeout:g} s")
        return act

    def _start(self, cmd: Command, t: float, act: Actuation) -> None:
        c = self.config
        self._active = cmd
        self._t0 = self._best_t = t
        self._best = math.inf
        self._t_tick = None
        if cmd.kind in CARTESIAN_KINDS:
            if cmd.position is None or cmd.rotation is None or not np.all(np.isfinite(cmd.position)) \
                    or not np.all(np.isfinite(cmd.rotation)) or not (cmd.speed > 0):
                self._finish(False, f"{cmd.kind.value}: bad target")
        elif cmd.kind == CommandKind.ROTATE_WRIST:
            if not math.isfinite(cmd.wrist_angle):
                self._finish(False, "ROTATE_WRIST: bad target")
            else:
                act.wrist_target = float(cmd.wrist_angle)
        elif cmd.kind == CommandKind.CLOSE_GRIPPER:
            act.gripper_goal = (0.0, c.close_effort, cmd.seq)
        elif cmd.kind == CommandKind.OPEN_GRIPPER:
            act.gripper_goal = (c.open_gap, c.close_effort, cmd.seq)

    def _cartesian(self, a: Command, t, position, rotation, act: Actuation) -> None:
        c = self.config
        if t - self._t0 > c.move_timeout:
            self._finish(False, f"{a.kind.value}: not there after {c.move_timeout:g} s")
            return
        if self._t_tick is not None and t - self._t_tick > c.tick_gap:
            self._best_t += t - self._t_tick  # held up, not blocked: the gap does not count
        self._t_tick = t
        if position is None or rotation is None:
            # No (fresh) pose: hold still and wait; the stall clock waits too, move_timeout does not.
            self._best_t = t
            return
        dp, dr = pose_error(position, rotation, a.position, a.rotation)
        ep, er = float(np.linalg.norm(dp)), float(np.linalg.norm(dr))
        if ep < c.position_tolerance and er < c.rotation_tolerance:
            self._finish(True, f"{a.kind.value} done")
            return
        err = ep + 0.1 * er
        near = ep < c.near_tolerance and er < c.near_rotation
        act.twist = cartesian_twist(position, rotation, a.position, a.rotation, a.speed, c.gain, c.max_angular)
        blocked_after = c.insert_stall_time if a.kind == CommandKind.INSERT else c.stall_time
        if err < self._best - c.stall_progress:
            self._best, self._best_t = err, t
        elif t - self._best_t > blocked_after:
            act.twist = np.zeros(6)
            if a.kind == CommandKind.BACKOFF:  # as far back as the arm goes
                self._finish(True, f"BACKOFF stopped {err * 100:.1f} cm short (the arm goes no farther)")
                return
            if a.kind == CommandKind.INSERT:  # the fingers are on something
                self._finish(True, f"INSERT blocked {err * 100:.1f} cm short: closing there")
                return
            if near:  # stopped just short (a held load, the joints' friction): close enough
                self._finish(True, f"{a.kind.value} settled {ep * 1000:.1f} mm, {math.degrees(er):.1f} deg short")
                return
            self._finish(False, f"{a.kind.value}: no progress for {c.stall_time:g} s "
                                "(joint limits, workspace or singularity)")


__all__ = ["MotionConfig", "MotionExecutor", "Actuation", "cartesian_twist", "pose_error", "OPEN_GAP"]
