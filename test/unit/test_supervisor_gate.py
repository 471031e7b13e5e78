"""The grasp supervisor's MotionGate (no motion after a cancel) and goal checks (bad timeouts)."""
import math
import threading

import pytest

from fastorient.control.supervisor.gate import MAX_GOAL_TIMEOUT, MotionGate, goal_timeout


# ----------------------------------------------------------------- goal timeout
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, -1.0, -1e-9, 1e308,
                                   MAX_GOAL_TIMEOUT * 1.0001])
def test_bad_goal_timeouts_are_refused_with_a_reason(value):
    with pytest.raises(ValueError, match=r"bad goal: timeout = .* expected 0") as err:
        goal_timeout(value, 60.0)
    assert repr(float(value)) in str(err.value)


@pytest.mark.parametrize("value", ["10", None, True, [1.0]])
def test_goal_timeouts_that_are_not_numbers_are_refused(value):
    with pytest.raises(ValueError, match="bad goal: timeout must be a number"):
        goal_timeout(value, 60.0)


def test_zero_means_the_default_and_good_values_pass():
    assert goal_timeout(0.0, 60.0) == 60.0
    assert goal_timeout(0, 12.5) == 12.5
    assert goal_timeout(5.0, 60.0) == 5.0
    assert goal_timeout(MAX_GOAL_TIMEOUT, 60.0) == MAX_GOAL_TIMEOUT


# ----------------------------------------------------------------- gate
class Robot:
    """Records what reached the robot, in order."""

    def __init__(self):
        self.events = []

    def stop(self):
        self.events.append("stop")

    def move(self):
        self.events.append("move")


def test_closed_gate_stops_at_once_and_passes_only_stops():
    robot = Robot()
    gate = MotionGate(robot.stop)
    assert gate.closed_reason == "no goal"
    assert not gate.send(True, robot.move)  # closed before the first goal
    gate.open()
    assert gate.closed_reason is None
    assert gate.send(True, robot.move)
    assert gate.close("preempted: cancelled by the client")
    assert robot.events == ["move", "stop"]
    assert not gate.send(True, robot.move)
    assert gate.send(False, robot.stop)
    assert not gate.close("again")  # already closed: the robot is stopped again all the same
    assert gate.closed_reason == "preempted: cancelled by the client"
    assert robot.events == ["move", "stop", "stop", "stop"]


def test_no_motion_after_close_even_from_a_loop_running_at_the_same_time():
    # A goal loop sends motion as fast as it can while another thread cancels: whatever the
    # interleaving, nothing moves after the stop that close() sent.
    for _ in range(50):
        robot = Robot()
        gate = MotionGate(robot.stop)
        gate.open()
        started, done = threading.Event(), threading.Event()

        def loop():
            started.set()
            while not done.is_set():
                gate.send(True, robot.move)

        t = threading.Thread(target=loop)
        t.start()
        started.wait()
        gate.close("cancel")
        n_at_close = len(robot.events)
        done.set()
        t.join()
        first_stop = robot.events.index("stop")
        assert "move" not in robot.events[first_stop:]
        assert len(robot.events) == n_at_close  # the loop was refused from then on
