"""SimDriver: what a real UR arm's driver and a parallel gripper's driver do, on a SimWorld.

The grasp is meant to move only through the interface a real set-up offers:

- ur_robot_driver's ``joint_group_vel_controller``: six joint velocities (rad/s, in the order
  of :data:`~fastorient.sim.urdf_model.ARM_JOINTS`), followed until the next command;
- a gripper driver behind ``control_msgs/GripperCommandAction``: a goal gap between the finger
  pads (m) and a force limit (N); it ends like a real parallel gripper's does, with
  ``reached_goal`` when the gap is at the goal, or ``stalled`` when the fingers stopped short
  of it -- closing on an object stops at the object's width, which is how a grasp supervisor
  knows it holds something.

:class:`SimDriver` is that stand-in, with no ROS in it: sim_node (fastorient.ros.sim_node, via
fastorient.sim.runner) puts it on the ROS topics and the action, and a lock-step evaluation
calls the same object directly, so both run the same, deterministic, code::

    driver = SimDriver(world)                     # world: a SimWorld after reset()
    driver.command_velocity([0, 0, 0, 0, 0, 0.5]) # wrist_3 at 0.5 rad/s
    driver.step(120)                              # 0.5 s of physics, commands applied
    goal = driver.gripper_goal(0.0, 40.0)         # close with 40 N
    while driver.gripper_state().active: driver.step(1)
    s = driver.gripper_state()                    # s.stalled, s.position = the object's width

Arm. A command is checked (six finite values within ``world.robot.max_velocity``); a bad one
raises ValueError and the arm holds still. The arm follows a good one until the next command,
or until it is ``command_timeout`` simulated seconds old: then it holds still (position control
on the measured joints). ur_robot_driver itself holds the last command for ever; the timeout is
this stand-in's own safety net, so that a test or a crashed client cannot send the simulated arm
through the table. On the real arm the guard is the arm bridge's watchdog. A zero command holds
still at once.

Gripper. The gap is the distance between the finger pads: the sum of the two prismatic finger
joints (each 0 closed, ``FINGER_TRAVEL`` fully open), 0 .. :data:`MAX_GAP`. A goal drives both
fingers to half the goal gap each with a force limit of ``max_effort`` N per finger (``<= 0``:
the gripper's default force ``FINGER_FORCE``; more than that is capped to it: the motor's
limit). After every physics step the goal is checked, in this order:

- ``reached_goal``: the gap is within ``gripper_tolerance`` of the goal;
- ``stalled``: the gap has changed by less than ``stall_speed`` * dt per step for
  ``stall_steps`` steps in a row (after the fingers had ``stall_steps`` steps to start moving);
- timeout: ``gripper_timeout`` simulated seconds without either.

A finished goal leaves the motors as they are: fingers that stalled on an object keep squeezing
it with the goal's force, as a real gripper does. :meth:`gripper_cancel` stops the fingers where
they are. ``effort`` is the grip force: the mean of the two finger motors' applied force (N).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from fastorient.sim import urdf_model
from fastorient.sim.physics import TIME_STEP

#: The largest gap between the finger pads (m): both fingers fully open.
MAX_GAP = 2.0 * urdf_model.FINGER_TRAVEL

#: Gripper goal outcomes (GripperState.outcome); None while the goal runs or when there is none.
OUTCOMES = ("reached", "stalled", "timeout", "canceled", "reset")


@dataclass(frozen=True)
class GripperState:
    """The gripper now, and how its last goal ended.

    Attributes:
        position: gap between the finger pads (m).
        effort: grip force: mean applied force of the two finger motors (N, >= 0).
        stalled: the last goal ended with the fingers stopped short of its gap.
        reached_goal: the last goal ended with the gap at its goal.
        active: a goal is running.
        goal_id: the last goal's id (0: none yet).
        goal_position: the last goal's gap (m; NaN: none).
        max_effort: the last goal's force limit per finger (N).
        outcome: one of :data:`OUTCOMES` when the last goal has ended, None while it runs.
    """

    position: float
    effort: float
    stalled: bool
    reached_goal: bool
    active: bool
    goal_id: int
    goal_position: float
    max_effort: float
    outcome: Optional[str]


class SimDriver:
    """ur_robot_driver's velocity controller and a parallel gripper driver on a SimWorld.

    Args:
        world: a SimWorld (after ``reset``; call :meth:`reset` after every later world reset).
        command_timeout: [s, simulated] a velocity command older than this stops the arm.
        gripper_tolerance: [m] a goal is reached when the gap is this close to it.
        stall_speed: [m/s] the gap changing slower than this counts as not moving.
        stall_steps: physics steps of not moving that make a stall (also the start-up grace).
        gripper_timeout: [s, simulated] a goal that neither reaches nor stalls ends then.
    """

    def __init__(self, world, command_timeout: float = 0.5, gripper_tolerance: float = 0.002,
                 stall_speed: float = 0.01, stall_steps: int = 12, gripper_timeout: float = 3.0):
        for name, value in (("command_timeout", command_timeout),
                            ("gripper_tolerance", gripper_tolerance), ("stall_speed", stall_speed),
                            ("gripper_timeout", gripper_timeout)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        if int(stall_steps) < 1:
            raise ValueError(f"stall_steps must be >= 1, got {stall_steps!r}")
        self.world = world
        self.command_timeout = float(command_timeout)
        self.gripper_tolerance = float(gripper_tolerance)
        self.stall_speed = float(stall_speed)
        self.stall_steps = int(stall_steps)
        self.gripper_timeout = float(gripper_timeout)
        self._goal_seq = 0
        self.reset()

    # ---------------------------------------------------------------- state
    def reset(self) -> None:
        """Forget every command (after a world reset: the new robot holds its start pose).

        A running gripper goal ends with outcome "reset".
        """
        self._velocity: Optional[np.ndarray] = None   # the command being followed
        self._velocity_t = 0.0                          # its sim time
        if getattr(self, "_goal", None) is not None and self._goal["outcome"] is None:
            self._goal["outcome"] = "reset"
        self._goal = None
        self._last_gap = None

    @property
    def velocity(self) -> Optional[np.ndarray]:
        """The joint velocities being followed (rad/s), None when the arm holds still."""
        return None if self._velocity is None else self._velocity.copy()

    def joint_states(self) -> dict[str, tuple[float, float, float]]:
        """name -> (position, velocity, effort) of the six arm and two finger joints."""
        return self.world.joint_states()

    # ------------------------------------------------------------------ arm
    def check_velocity(self, qd) -> np.ndarray:
        """``qd`` as a (6,) array if it is a valid command; ValueError saying why otherwise."""
        try:
            arr = np.asarray(qd, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"a velocity command is 6 numbers (rad/s), got {qd!r}") from None
        names = urdf_model.ARM_JOINTS
        if arr.shape != (len(names),):
            raise ValueError(f"a velocity command is {len(names)} values (rad/s, {', '.join(names)}), "
                             f"got {arr.size}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"velocity command has a non-finite value: {arr.tolist()}")
        vmax = self._max_velocity()
        over = np.abs(arr) > vmax * (1 + 1e-9)
        if np.any(over):
            i = int(np.argmax(over))
            raise ValueError(f"{names[i]} velocity {arr[i]:.4f} rad/s exceeds its limit "
                             f"{vmax[i]:.4f} rad/s")
        return arr

    def _max_velocity(self) -> np.ndarray:
        robot = self.world.robot
        if robot is not None:
            return np.asarray(robot.max_velocity, dtype=float)
        return np.array([urdf_model.JOINT_LIMITS[n][2] for n in urdf_model.ARM_JOINTS])

    def command_velocity(self, qd, t: Optional[float] = None) -> None:
        """Follow joint velocities ``qd`` (rad/s, 6, ARM_JOINTS order) from simulated time ``t``.

        Args:
            qd: the six joint velocities; all zero = hold still now.
            t: when the command was given (simulated s; default now); it expires
                ``command_timeout`` after that.

        Raises:
            ValueError: not 6 finite values within the joint velocity limits; the arm then
                holds still (no motion from a bad command).
        """
        try:
            arr = self.check_velocity(qd)
        except ValueError:
            self.hold()
            raise
        if not np.any(arr):
            # Hold where the arm stopped: re-targeting the measured joints on every zero command
            # would let the arm creep (sag under gravity, give way under the fingers' squeeze).
            if self._velocity is not None:
                self.hold()
            return
        self._velocity = arr
        self._velocity_t = self.world.sim_time if t is None else float(t)
        if self._expired():
            self.hold()
            return
        self.world.robot.set_arm_velocity(arr)

    def hold(self) -> None:
        """Stop the arm where it is: position control on the measured joints."""
        self._velocity = None
        robot = self.world.robot
        if robot is not None:
            robot.set_arm_target(robot.arm_q())

    def _expired(self) -> bool:
        now = self.world.sim_time
        age = now - self._velocity_t
        return age > self.command_timeout or age < -1e-9  # negative: a command from before a reset

    # -------------------------------------------------------------- gripper
    def gap(self) -> float:
        """The gap between the finger pads now (m)."""
        return float(np.sum(self.world.robot.finger_q()))

    def _finger_effort(self) -> float:
        states = self.world.robot.joint_states()
        return float(np.mean([abs(states[n][2]) for n in urdf_model.FINGER_JOINTS]))

    def gripper_goal(self, position: float, max_effort: float = 0.0) -> int:
        """Start a gripper goal (a running one is replaced); returns its id.

        Args:
            position: the gap between the finger pads (m), 0 (closed) .. :data:`MAX_GAP`.
            max_effort: force limit per finger (N); <= 0: ``FINGER_FORCE``; capped to it.

        Raises:
            ValueError: a position that is not finite or outside 0 .. MAX_GAP, or a non-finite
                max_effort (nothing changes).
        """
        position, max_effort = float(position), float(max_effort)
        if not math.isfinite(position) or not (-1e-9 <= position <= MAX_GAP + 1e-9):
            raise ValueError(f"gripper position must be a gap in [0, {MAX_GAP:g}] m, got {position!r}")
        if not math.isfinite(max_effort):
            raise ValueError(f"gripper max_effort must be finite (N; <= 0 = default), got {max_effort!r}")
        position = min(max(position, 0.0), MAX_GAP)
        force = urdf_model.FINGER_FORCE if max_effort <= 0 else min(max_effort, urdf_model.FINGER_FORCE)
        if self._goal is not None and self._goal["outcome"] is None:
            self._goal["outcome"] = "canceled"
        self._goal_seq += 1
        self._goal = {"id": self._goal_seq, "position": position, "force": force,
                      "start": self.world.sim_time, "steps": 0, "still": 0, "outcome": None}
        self._last_gap = self.gap()
        self.world.robot.set_finger_target(position / 2.0, force=force)
        self._check_goal()  # already there: done at once
        return self._goal_seq

    def gripper_cancel(self) -> None:
        """End a running goal (outcome "canceled"): the fingers stop where they are."""
        goal = self._goal
        if goal is None or goal["outcome"] is not None:
            return
        goal["outcome"] = "canceled"
        self.world.robot.set_finger_target(self.gap() / 2.0, force=goal["force"])

    def gripper_state(self) -> GripperState:
        """The gripper now and its last goal (see :class:`GripperState`)."""
        goal = self._goal
        outcome = None if goal is None else goal["outcome"]
        return GripperState(
            position=self.gap(), effort=self._finger_effort(),
            stalled=outcome == "stalled", reached_goal=outcome == "reached",
            active=goal is not None and outcome is None,
            goal_id=0 if goal is None else goal["id"],
            goal_position=math.nan if goal is None else goal["position"],
            max_effort=urdf_model.FINGER_FORCE if goal is None else goal["force"],
            outcome=outcome)

    def _check_goal(self) -> None:
        goal = self._goal
        gap = self.gap()
        if abs(gap - goal["position"]) <= self.gripper_tolerance:
            goal["outcome"] = "reached"
            return
        moved = abs(gap - self._last_gap) if self._last_gap is not None else math.inf
        self._last_gap = gap
        if goal["steps"] > 0:
            goal["still"] = goal["still"] + 1 if moved < self.stall_speed * TIME_STEP else 0
        if goal["steps"] >= self.stall_steps and goal["still"] >= self.stall_steps:
            goal["outcome"] = "stalled"
        elif self.world.sim_time - goal["start"] > self.gripper_timeout:
            goal["outcome"] = "timeout"

    # ---------------------------------------------------------------- steps
    def after_step(self) -> None:
        """What the drivers do after every physics step: the command timeout, the goal's end.

        :meth:`step` calls it; a runner that steps the world itself (inside the world's own
        motions) calls it after each of those steps instead.
        """
        if self.world.robot is None:
            return
        if self._velocity is not None and self._expired():
            self.hold()
        goal = self._goal
        if goal is not None and goal["outcome"] is None:
            goal["steps"] += 1
            self._check_goal()

    def step(self, n: int = 1) -> None:
        """Advance the world ``n`` physics steps, applying the commands."""
        for _ in range(int(n)):
            self.world.step(1)
            self.after_step()


__all__ = ["SimDriver", "GripperState", "MAX_GAP", "OUTCOMES"]
