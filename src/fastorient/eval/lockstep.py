"""The grasp's robot interface in lock-step: what the ROS graph does, on one thread, in simulated time.

:class:`LockstepRobot` stands for the whole graph behind the grasp supervisor: the wrist camera,
joint_states, tf (the URDF's chain, :class:`~fastorient.control.arm_kinematics.ArmChain`, on the
measured joints, after the simulated base pose), the arm bridge
(:class:`~fastorient.control.arm_bridge.ArmBridge`) and the drivers
(:class:`~fastorient.sim.driver.SimDriver`: the velocity controller and the gripper). The
supervisor's commands go through the same :class:`~fastorient.control.motion_executor.MotionExecutor`
as in the ROS node, so the evaluation measures the grasp the ROS path makes. Nothing the
supervisor sees comes from the simulator's ground truth.

Each :meth:`execute` is one control tick (``control_period``, 1/60 s): the executor's twist and
wrist target go to the bridge, whose joint velocities the driver follows, the bridge being
updated every ``bridge_steps`` physics steps. Camera frames come every ``camera_period`` (0.1 s)
while the supervisor looks at them, and are only rendered then.
"""
from __future__ import annotations

import math

import numpy as np

from fastorient.control.arm_bridge import ArmBridge, BridgeConfig
from fastorient.control.arm_kinematics import ArmChain
from fastorient.control.intrinsics import Intrinsics
from fastorient.control.motion_executor import MotionConfig, MotionExecutor
from fastorient.control.supervisor import GripperState, Observation
from fastorient.sim.driver import SimDriver
from fastorient.sim.physics import PHYSICS_RATE
from fastorient.sim.robot import urdf_path
from fastorient.sim.scene import ROBOT_BASE, ROBOT_YAW, TABLE


def base_pose() -> tuple[np.ndarray, np.ndarray]:
    """The simulated arm's base in the world (what sim_node publishes as world -> base_link)."""
    c, s = math.cos(ROBOT_YAW), math.sin(ROBOT_YAW)
    return np.array(ROBOT_BASE, dtype=float), np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class LockstepRobot:
    """Camera, joints, tf, arm bridge and drivers of one SimWorld, stepped by the caller.

    Args:
        world: a SimWorld after ``reset`` (a new LockstepRobot per scene).
        control_period: seconds per :meth:`execute` (rounded to physics steps).
        camera_period: seconds between camera frames while the supervisor looks.
        bridge_steps: physics steps per arm-bridge update.
        bridge_config, motion_config: the bridge's and the executor's settings.
        on_frame: optional ``f(stage, rgb)`` called with every rendered frame (pictures).
    """

    def __init__(self, world, control_period: float = 1.0 / 60.0, camera_period: float = 0.1,
                 bridge_steps: int = 2, bridge_config: BridgeConfig = BridgeConfig(),
                 motion_config: MotionConfig = MotionConfig(), on_frame=None):
        self.world = world
        self.driver = SimDriver(world)
        self.chain = ArmChain.from_urdf(urdf_path())
        self.bridge = ArmBridge(self.chain, bridge_config)
        self.executor = MotionExecutor(motion_config)
        self.n_steps = max(1, int(round(control_period * PHYSICS_RATE)))
        self.bridge_steps = max(1, int(bridge_steps))
        self.camera_period = float(camera_period)
        self.on_frame = on_frame
        k, w, h = world.camera_intrinsics()
        self.intrinsics = Intrinsics.from_k(k, w, h)
        self._base = base_pose()
        self._pose = None             # (world.steps, position, rotation) of the last camera_pose
        self._frame_seq = 0
        self._next_frame = -math.inf
        self._gripper_seq = None      # (driver goal id, supervisor seq) of the running gripper goal
        self._twisting = False
        self.renders = 0

    # ------------------------------------------------------------ state
    def camera_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The camera's world pose as tf gives it: world -> base_link -> (URDF chain) -> optical frame."""
        steps = self.world.steps
        if self._pose is None or self._pose[0] != steps:   # observe and execute share a tick
            pos, rot = self.chain.fk(self.world.robot.arm_q())
            bp, br = self._base
            self._pose = (steps, bp + br @ pos, br @ rot)
        return self._pose[1].copy(), self._pose[2].copy()

    def _gripper_result(self):
        if self._gripper_seq is None:
            return None
        goal_id, seq = self._gripper_seq
        g = self.driver.gripper_state()
        if g.goal_id != goal_id or g.outcome is None:
            return None
        return GripperState(position=g.position, effort=g.effort, stalled=g.stalled,
                            reached_goal=g.reached_goal, seq=seq)

    def observe(self, stage, wants_frame: bool = True) -> Observation:
        """What the supervisor sees now (a frame when it looks and one is due)."""
        w = self.world
        t = w.sim_time
        rgb = seq = None
        if wants_frame and t + 1e-9 >= self._next_frame:
            rgb = w.camera_rgb()
            self.renders += 1
            self._frame_seq += 1
            seq = self._frame_seq
            self._next_frame = t + self.camera_period
            if self.on_frame is not None:
                self.on_frame(stage, rgb)
        q = w.robot.arm_q()
        pos, rot = self.camera_pose()
        return Observation(
            t=t, rgb=rgb, frame_seq=seq, frame_stamp=t if rgb is not None else None,
            intrinsics=self.intrinsics, wrist_angle=float(q[5]), joint_positions=tuple(q),
            camera_position=pos, camera_rotation=rot, surface_z=TABLE.top_z,
            done_seq=self.executor.done_seq, failed_seq=self.executor.failed_seq,
            gripper=self.executor.gripper, gripper_opening=self.driver.gap())

    # ------------------------------------------------------------ commands
    def execute(self, cmd) -> None:
        """One control tick of ``cmd`` (a supervisor Command)."""
        w = self.world
        t = w.sim_time
        pos, rot = self.camera_pose()
        act = self.executor.step(cmd, t, pos, rot, float(w.robot.arm_q()[5]), self._gripper_result())
        if act.stop:
            self.bridge.stop("supervisor stopped")
            self.driver.gripper_cancel()
            self._twisting = False
        moving = bool(np.any(act.twist != 0))
        try:
            if act.wrist_target is not None:
                self.bridge.command_wrist(act.wrist_target, t)
            if act.gripper_goal is not None:
                gap, effort, seq = act.gripper_goal
                self._gripper_seq = (self.driver.gripper_goal(gap, effort), seq)
            if moving or self._twisting:   # a zero twist once after motion: stop now, not at the watchdog
                self.bridge.command_twist(act.twist, t)
        except ValueError as err:  # refused by the bridge or the driver: that motion failed, nothing moves
            self.executor.fail(str(err))
            moving = False
        self._twisting = moving
        done = 0
        while done < self.n_steps:
            n = min(self.bridge_steps, self.n_steps - done)
            out = self.bridge.update(w.robot.arm_q(), w.sim_time)
            self.driver.command_velocity(out.qdot, w.sim_time)
            self.driver.step(n)
            done += n


__all__ = ["LockstepRobot", "base_pose"]
