"""The lock-step robot interface: camera twists through the arm bridge and the driver stand-in.

The same path as on ROS (TwistStamped -> arm_bridge_node -> joint_group_vel_controller ->
joint_states -> tf), in one thread: the camera moves as commanded, tf's pose (the URDF chain on
the measured joints) is PyBullet's, and the wrist turns to a target.
"""
import numpy as np
import pytest

from fastorient.control.supervisor import Command, CommandKind, Stage
from fastorient.eval.lockstep import LockstepRobot
from fastorient.eval.trial import make_world


@pytest.fixture(scope="module")
def world():
    w = make_world()
    yield w
    w.close()


def test_tf_pose_is_the_simulated_camera(world):
    world.reset("banana", "beige", "angulated", seed=3)
    robot = LockstepRobot(world)
    pos, rot = robot.camera_pose()
    sim = world.camera_pose()
    np.testing.assert_allclose(pos, sim.position, atol=1e-6)
    np.testing.assert_allclose(rot, sim.rotation, atol=1e-6)


def test_a_camera_twist_moves_the_camera_along_its_axis_and_stops(world):
    world.reset("banana", "beige", "top", seed=0)
    robot = LockstepRobot(world)
    pos0, rot0 = robot.camera_pose()
    twist = Command(CommandKind.TWIST, Stage.SERVO, twist=np.array([0.0, 0.0, 0.05, 0.0, 0.0, 0.0]))
    t0 = world.sim_time
    while world.sim_time - t0 < 0.5 - 1e-9:
        robot.execute(twist)
    robot.execute(Command(CommandKind.HOLD, Stage.SERVO))
    pos1, rot1 = robot.camera_pose()
    np.testing.assert_allclose(pos1 - pos0, rot0[:, 2] * 0.025, atol=0.004)
    assert np.degrees(np.arccos(np.clip((np.trace(rot0.T @ rot1) - 1) / 2, -1, 1))) < 0.5
    for _ in range(30):  # held: nothing moves any more
        robot.execute(Command(CommandKind.HOLD, Stage.SERVO))
    np.testing.assert_allclose(robot.camera_pose()[0], pos1, atol=0.002)


def test_a_wrist_target_is_reached_through_the_bridge(world):
    world.reset("banana", "beige", "top", seed=0)
    robot = LockstepRobot(world)
    q6 = float(world.robot.arm_q()[5])
    cmd = Command(CommandKind.ROTATE_WRIST, Stage.ORIENT, seq=1, wrist_angle=q6 + 0.6)
    for _ in range(300):
        robot.execute(cmd)
        if robot.executor.done_seq == 1:
            break
    assert robot.executor.done_seq == 1
    assert float(world.robot.arm_q()[5]) == pytest.approx(q6 + 0.6, abs=robot.executor.config.wrist_tolerance)
