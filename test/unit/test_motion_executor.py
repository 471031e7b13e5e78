"""MotionExecutor: supervisor commands -> twists, wrist targets, gripper goals (no ROS, no simulator).

The "robot" is a free-flying camera that follows the commanded twist exactly (or, for the stall
tests, does not move at all).
"""
import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from fastorient.control.motion_executor import MotionConfig, MotionExecutor, cartesian_twist, pose_error
from fastorient.control.supervisor import Command, CommandKind, GripperState, Stage

DT = 0.02
DOWN = np.column_stack([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])


def integrate(pos, rot, twist, dt=DT):
    """Move a camera by its own-frame twist for dt."""
    v, w = rot @ twist[:3], rot @ twist[3:]
    r, _ = cv2.Rodrigues(w * dt)
    return pos + v * dt, r @ rot


def move_cmd(kind, position, rotation, seq=1, speed=0.15):
    return Command(kind, Stage.GRASP, seq, position=np.asarray(position, float), rotation=np.asarray(rotation, float),
                   speed=speed)


def run_move(cmd, pos, rot, follow=True, ticks=2000):
    ex = MotionExecutor()
    t = 0.0
    speeds = []
    for _ in range(ticks):
        act = ex.step(cmd, t, pos, rot)
        speeds.append(float(np.linalg.norm(act.twist[:3])))
        if follow:
            pos, rot = integrate(pos, rot, act.twist)
        t += DT
        if ex.done_seq == cmd.seq or ex.failed_seq == cmd.seq:
            break
    return ex, pos, rot, t, speeds


def test_a_cartesian_move_ends_at_its_target_within_tolerance_and_speed():
    pos0 = np.array([0.5, 0.1, 1.0])
    target_rot = cv2.Rodrigues(np.array([0.0, 0.0, 0.6]))[0] @ DOWN
    cmd = move_cmd(CommandKind.PREGRASP, pos0 + [0.2, -0.1, -0.15], target_rot, speed=0.2)
    ex, pos, rot, t, speeds = run_move(cmd, pos0, DOWN)
    assert ex.done_seq == 1 and ex.failed_seq == -1
    dp, dr = pose_error(pos, rot, cmd.position, cmd.rotation)
    assert np.linalg.norm(dp) < ex.config.position_tolerance
    assert np.linalg.norm(dr) < ex.config.rotation_tolerance
    assert max(speeds) <= 0.2 + 1e-9


def test_a_move_that_makes_no_progress_fails_but_a_backoff_is_done_where_it_stops():
    pos0 = np.array([0.5, 0.0, 1.0])
    ex, _, _, t, _ = run_move(move_cmd(CommandKind.LIFT, pos0 + [0, 0, 0.05], DOWN), pos0, DOWN, follow=False)
    assert ex.failed_seq == 1 and ex.done_seq == -1 and "no progress" in ex.message
    assert t == pytest.approx(ex.config.stall_time, abs=3 * DT)
    ex, _, _, _, _ = run_move(move_cmd(CommandKind.BACKOFF, pos0 + [0, 0, 0.1], DOWN), pos0, DOWN, follow=False)
    assert ex.done_seq == 1 and ex.failed_seq == -1 and "short" in ex.message


def test_a_move_that_stops_just_short_is_done_there():
    pos0 = np.array([0.5, 0.0, 1.0])
    ex, _, _, t, _ = run_move(move_cmd(CommandKind.LIFT, pos0 + [0.004, 0, 0], DOWN), pos0, DOWN, follow=False)
    assert ex.done_seq == 1 and ex.failed_seq == -1 and "settled 4.0 mm" in ex.message
    assert t == pytest.approx(ex.config.stall_time, abs=3 * DT)


def test_a_blocked_final_approach_ends_there_soon_instead_of_pushing():
    pos0 = np.array([0.5, 0.0, 1.0])
    ex, _, _, t, _ = run_move(move_cmd(CommandKind.INSERT, pos0 + [0, 0, -0.05], DOWN), pos0, DOWN, follow=False)
    assert ex.done_seq == 1 and ex.failed_seq == -1 and "blocked" in ex.message
    assert t == pytest.approx(ex.config.insert_stall_time, abs=3 * DT) and t < ex.config.stall_time


def test_a_bad_target_fails_at_once_without_motion():
    ex = MotionExecutor()
    act = ex.step(move_cmd(CommandKind.LIFT, [np.nan, 0, 0], DOWN), 0.0, np.zeros(3), DOWN)
    assert ex.failed_seq == 1 and not np.any(act.twist)


def test_no_pose_holds_still_waits_and_fails_only_at_the_move_timeout():
    ex = MotionExecutor()
    cmd = move_cmd(CommandKind.LIFT, [0, 0, 0.5], DOWN)
    t = 0.0
    while ex.failed_seq != 1 and t < 30.0:
        act = ex.step(cmd, t, None, None)
        assert not np.any(act.twist)
        t += DT
    assert ex.failed_seq == 1 and "not there after" in ex.message
    assert t == pytest.approx(ex.config.move_timeout, abs=3 * DT)


def test_a_pose_that_comes_back_after_a_gap_finishes_the_move():
    ex = MotionExecutor()
    pos, rot = np.array([0.0, 0.0, 0.6]), DOWN
    cmd = move_cmd(CommandKind.INSERT, [0, 0, 0.5], DOWN)
    t = 0.0
    for i in range(600):
        gap = 20 <= i < 120  # two seconds without tf: longer than any stall time
        act = ex.step(cmd, t, None if gap else pos, None if gap else rot)
        if not gap:
            pos, rot = integrate(pos, rot, act.twist)
        t += DT
        if ex.done_seq == 1 or ex.failed_seq == 1:
            break
    assert ex.done_seq == 1 and "INSERT done" in ex.message


def test_wrist_rotation_sends_the_target_until_the_wrist_is_there():
    # Sent on every tick while it runs: a bridge that stopped (a watchdog) has dropped its target.
    ex = MotionExecutor()
    cmd = Command(CommandKind.ROTATE_WRIST, Stage.ORIENT, 3, wrist_angle=1.0)
    act = ex.step(cmd, 0.0, wrist_angle=0.2)
    assert act.wrist_target == 1.0
    hold = Command(CommandKind.HOLD, Stage.ORIENT, 3)
    assert ex.step(hold, 0.1, wrist_angle=0.6).wrist_target == 1.0 and ex.done_seq == -1
    last = ex.step(hold, 0.2, wrist_angle=1.0 - 0.5 * ex.config.wrist_tolerance)
    assert ex.done_seq == 3 and last.wrist_target is None
    assert ex.step(hold, 0.3, wrist_angle=1.0).wrist_target is None


def test_gripper_goal_is_done_when_its_own_result_comes():
    ex = MotionExecutor()
    cmd = Command(CommandKind.CLOSE_GRIPPER, Stage.GRASP, 5)
    act = ex.step(cmd, 0.0)
    assert act.gripper_goal == (0.0, ex.config.close_effort, 5)
    hold = Command(CommandKind.HOLD, Stage.GRASP, 5)
    ex.step(hold, 0.1, gripper_result=GripperState(0.03, stalled=True, seq=4))  # an older goal's
    assert ex.done_seq == -1
    ex.step(hold, 0.2, gripper_result=GripperState(0.03, stalled=True, seq=5))
    assert ex.done_seq == 5 and ex.gripper.stalled and ex.gripper.position == 0.03
    ex2 = MotionExecutor()
    ex2.step(cmd, 0.0)
    ex2.step(hold, ex2.config.gripper_timeout + 0.1)
    assert ex2.failed_seq == 5


def test_stop_and_bad_twists():
    ex = MotionExecutor()
    assert ex.step(Command(CommandKind.STOP, Stage.SERVO), 0.0).stop
    act = ex.step(Command(CommandKind.TWIST, Stage.SERVO, twist=np.array([0.1, 0, np.nan, 0, 0, 0])), 0.0)
    assert not np.any(act.twist)
    act = ex.step(Command(CommandKind.TWIST, Stage.SERVO, twist=np.array([0.01, 0, 0, 0, 0, 0])), 0.0)
    assert act.twist[0] == 0.01


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-2, 2), min_size=3, max_size=3), st.lists(st.floats(-3, 3), min_size=3, max_size=3),
       st.floats(0.01, 0.3))
def test_cartesian_twist_is_capped_and_points_at_the_target(offset, rvec, speed):
    pos = np.array([0.3, -0.2, 0.9])
    rot = cv2.Rodrigues(np.array([0.3, -0.1, 0.2]))[0]
    target = pos + np.array(offset)
    target_rot = cv2.Rodrigues(np.array(rvec))[0]
    cfg = MotionConfig()
    tw = cartesian_twist(pos, rot, target, target_rot, speed, cfg.gain, cfg.max_angular)
    assert np.linalg.norm(tw[:3]) <= speed + 1e-9 and np.linalg.norm(tw[3:]) <= cfg.max_angular + 1e-9
    if np.linalg.norm(offset) > 1e-6:
        assert float(np.dot(rot @ tw[:3], np.array(offset))) > 0  # toward the target


def test_a_control_loop_held_up_longer_than_the_stall_time_does_not_fail_its_move():
    # The move starts, then its next tick comes 2 s later (a decision that took long on a loaded
    # machine): no twist went out in between, so the arm's standing still is not a stall.
    pos0 = np.array([0.5, 0.0, 1.0])
    cmd = move_cmd(CommandKind.CENTRE, pos0 + [0.05, 0, 0], DOWN)
    ex = MotionExecutor()
    assert np.any(ex.step(cmd, 0.0, pos0, DOWN).twist)
    t = 2.0
    assert np.any(ex.step(cmd, t, pos0, DOWN).twist) and ex.failed_seq == -1
    # driven again, it gets there
    pos, rot = integrate(pos0, DOWN, ex.step(cmd, t, pos0, DOWN).twist)
    while ex.done_seq != cmd.seq and ex.failed_seq != cmd.seq and t < 10.0:
        t += DT
        act = ex.step(cmd, t, pos, rot)
        pos, rot = integrate(pos, rot, act.twist)
    assert ex.done_seq == cmd.seq
    # ticking on while the arm does not move still fails, a stall_time after the gap
    ex = MotionExecutor()
    ex.step(cmd, 0.0, pos0, DOWN)
    t = 2.0
    while ex.failed_seq != cmd.seq and t < 10.0:
        ex.step(cmd, t, pos0, DOWN)
        t += DT
    assert ex.failed_seq == cmd.seq and "no progress" in ex.message
    assert t - DT == pytest.approx(2.0 + ex.config.stall_time, abs=3 * DT)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0.005, 3.0), min_size=400, max_size=400))
def test_a_move_on_any_tick_schedule_never_fails_for_want_of_progress(gaps):
    """Ticks at any intervals: a tick that comes within ``tick_gap`` of the last drives the arm
    for the time between (at most the bridge's 0.1 s hold); one that comes later was held up
    (a long decision on a loaded machine) and the arm stood still in between, as in the Debian 13
    failure of grasp_robot_interface.test. The move never fails for want of progress: it is
    done, or (held up so often that the arm hardly moves) out of its move_timeout."""
    pos = np.array([0.5, 0.0, 1.0])
    rot = DOWN
    cmd = move_cmd(CommandKind.CENTRE, pos + [0.06, -0.03, 0.02], DOWN)
    ex = MotionExecutor()
    t = 0.0
    for gap in gaps:
        act = ex.step(cmd, t, pos, rot)
        if ex.done_seq == cmd.seq or ex.failed_seq == cmd.seq:
            break
        if gap <= MotionConfig().tick_gap:   # (the default: the world's, not the executor's)
            pos, rot = integrate(pos, rot, act.twist, dt=min(gap, 0.1))
        t += gap
    assert "no progress" not in ex.message
    assert ex.done_seq == cmd.seq or (ex.failed_seq == cmd.seq and "not there after" in ex.message)
