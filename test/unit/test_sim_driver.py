"""SimDriver: ur_robot_driver's velocity controller and a parallel gripper driver on a SimWorld."""
import math

import numpy as np
import pytest

from fastorient.sim import urdf_model
from fastorient.sim.driver import MAX_GAP, SimDriver
from fastorient.sim.physics import PHYSICS_RATE
from fastorient.sim.world import SimWorld

ARM = list(urdf_model.ARM_JOINTS)


@pytest.fixture(scope="module")
def world():
    w = SimWorld(renderer="tiny")
    yield w
    w.close()


@pytest.fixture
def driver(world):
    world.reset("banana", "beige", "top", yaw=0.5, seed=0)
    return SimDriver(world)


def steps(seconds):
    return int(round(seconds * PHYSICS_RATE))


def run_goal(driver, limit=4.0):
    for _ in range(steps(limit)):
        if not driver.gripper_state().active:
            break
        driver.step(1)
    return driver.gripper_state()


@pytest.mark.parametrize("joint, speed", [("wrist_3_joint", 0.5), ("shoulder_pan_joint", -0.2),
                                          ("wrist_1_joint", 0.3)])
def test_velocity_moves_that_joint_at_that_speed(world, driver, joint, speed):
    i = ARM.index(joint)
    qd = np.zeros(6)
    qd[i] = speed
    q0 = world.robot.arm_q()
    driver.command_velocity(qd)
    driver.step(steps(0.25))
    dq = world.robot.arm_q() - q0
    assert dq[i] == pytest.approx(speed * 0.25, abs=0.005)
    others = np.delete(dq, i)
    assert float(np.max(np.abs(others))) < 2e-3, f"other joints moved: {dq}"
    states = driver.joint_states()
    assert states[joint][1] == pytest.approx(speed, abs=0.02)


def test_a_stale_command_stops_the_arm(world, driver):
    assert driver.command_timeout == 0.5
    q0 = world.robot.arm_q()
    driver.command_velocity([0, 0, 0, 0, 0, 0.4])
    driver.step(steps(0.75))
    q1 = world.robot.arm_q()
    assert q1[5] - q0[5] == pytest.approx(0.4 * 0.5, abs=0.01)  # it moved for 0.5 s only
    assert driver.velocity is None
    driver.step(steps(0.5))
    assert float(np.max(np.abs(world.robot.arm_q() - q1))) < 1e-3


def test_new_command_replaces_and_zero_holds(world, driver):
    driver.command_velocity([0, 0, 0, 0, 0, 0.4])
    driver.step(steps(0.2))
    driver.command_velocity([0, 0, 0, 0, 0, -0.4])
    assert driver.velocity[5] == -0.4
    driver.step(steps(0.2))
    q1 = world.robot.arm_q()
    assert world.robot.arm_qd()[5] == pytest.approx(-0.4, abs=0.02)
    driver.command_velocity(np.zeros(6))
    assert driver.velocity is None
    driver.step(steps(0.3))
    assert abs(world.robot.arm_q()[5] - q1[5]) < 0.01  # stopped at once (within braking)


@pytest.mark.parametrize("bad, words", [
    ([0, 0, 0, 0, 0, math.nan], "non-finite"),
    ([0, 0, 0, 0, math.inf, 0], "non-finite"),
    ([0, 0, 0, 0, 0], "6 values"),
    ([0] * 7, "6 values"),
    ([0, 0, 3.5, 0, 0, 0], "elbow_joint velocity 3.5000 rad/s exceeds"),
    ([-2.2, 0, 0, 0, 0, 0], "shoulder_pan_joint"),
    (["fast", 0, 0, 0, 0, 0], "6 numbers"),
])
def test_bad_commands_are_refused_and_the_arm_holds(world, driver, bad, words):
    driver.command_velocity([0, 0, 0, 0, 0, 0.4])
    driver.step(steps(0.1))
    with pytest.raises(ValueError, match=words):
        driver.command_velocity(bad)
    assert driver.velocity is None
    driver.step(steps(0.1))  # braking after the hold
    q1 = world.robot.arm_q()
    driver.step(steps(0.4))
    assert float(np.max(np.abs(world.robot.arm_q() - q1))) < 1e-3


def test_gripper_closes_on_nothing_to_near_zero(world, driver):
    assert driver.gripper_state().position == pytest.approx(MAX_GAP, abs=1e-3)  # starts open
    driver.gripper_goal(0.0, 0.0)
    s = run_goal(driver)
    assert (s.reached_goal, s.stalled, s.active, s.outcome) == (True, False, False, "reached")
    assert s.position < driver.gripper_tolerance
    assert s.max_effort == urdf_model.FINGER_FORCE  # <= 0: the default force
    driver.gripper_goal(MAX_GAP, 20.0)
    s = run_goal(driver)
    assert s.reached_goal and s.position == pytest.approx(MAX_GAP, abs=driver.gripper_tolerance)
    driver.gripper_goal(0.05)
    s = run_goal(driver)
    assert s.reached_goal and s.position == pytest.approx(0.05, abs=driver.gripper_tolerance)


def test_gripper_stalls_on_the_red_bottle_at_its_width(world):
    world.reset("red_bottle", "beige", "top", yaw=0.7, seed=1)
    driver = SimDriver(world)
    assert world.move_along_approach(1.0)
    world.set_wrist_angle(world.wrist_angle() - world.ground_truth(with_mask=False).gripper_angle)
    centre, _ = world.object_pose()
    assert world.move_camera_linear(centre + [0, 0, urdf_model.TCP_Z - urdf_model.CAMERA_Z + 0.005],
                                    speed=0.1)
    driver.gripper_goal(0.0, 40.0)
    s = run_goal(driver)
    assert (s.stalled, s.reached_goal, s.outcome) == (True, False, "stalled")
    assert s.position == pytest.approx(2 * 0.033, abs=0.004)  # the bottle's diameter
    assert s.effort == pytest.approx(40.0, rel=0.1)
    assert world.is_held()
    driver.step(steps(0.5))  # the fingers keep squeezing after the goal ended
    assert world.is_held() and driver.gripper_state().position == pytest.approx(s.position, abs=0.002)


def test_bad_gripper_goals_change_nothing(world, driver):
    for position, effort, words in ((math.nan, 10.0, "gap"), (-0.01, 10.0, "gap"),
                                    (MAX_GAP + 0.01, 10.0, "gap"), (0.0, math.nan, "max_effort")):
        with pytest.raises(ValueError, match=words):
            driver.gripper_goal(position, effort)
    assert driver.gripper_state().goal_id == 0
    driver.step(steps(0.2))
    assert driver.gripper_state().position == pytest.approx(MAX_GAP, abs=1e-3)
    driver.gripper_goal(0.1, 500.0)
    assert driver.gripper_state().max_effort == urdf_model.FINGER_FORCE  # capped


def test_gripper_cancel_stops_the_fingers_and_a_new_goal_replaces(world, driver):
    first = driver.gripper_goal(0.0)
    driver.step(20)
    second = driver.gripper_goal(0.0)
    assert second == first + 1 and driver.gripper_state().active
    driver.step(10)
    driver.gripper_cancel()
    s = driver.gripper_state()
    assert (s.outcome, s.active, s.stalled, s.reached_goal) == ("canceled", False, False, False)
    driver.step(steps(0.3))
    assert driver.gripper_state().position == pytest.approx(s.position, abs=0.003)
    assert 0.02 < s.position < MAX_GAP - 0.02


def test_gripper_timeout_and_reset_end_a_goal(world):
    world.reset("banana", "beige", "top", yaw=0.5, seed=0)
    driver = SimDriver(world, gripper_timeout=0.1)
    driver.gripper_goal(0.0)
    s = run_goal(driver)
    assert (s.outcome, s.stalled, s.reached_goal) == ("timeout", False, False)
    assert s.position > 0.05  # it was still closing
    driver.gripper_goal(MAX_GAP)
    driver.reset()
    assert driver.gripper_state().goal_id == 0 and not driver.gripper_state().active


def test_options_are_checked(world):
    for kwargs in ({"command_timeout": 0.0}, {"gripper_tolerance": -1.0}, {"stall_steps": 0},
                   {"gripper_timeout": math.inf}):
        with pytest.raises(ValueError):
            SimDriver(world, **kwargs)
