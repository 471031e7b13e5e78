"""TeleopArbiter: user motion vs. the grasp supervisor, one zero after motion, re-arm after a grasp,
the automatic-wrist toggle and the wrist buttons, refusing a grasp with nothing in view."""
import pytest

from fastorient.teleop.arbiter import NOTHING_IN_VIEW, GraspView, TeleopArbiter
from fastorient.teleop.gaze import GazeCommand
from fastorient.teleop.joystick import JoyCommand

MOVE = JoyCommand(linear=(0.05, 0.0, 0.0), enabled=True, stale=False)
HELD_STILL = JoyCommand(linear=(0.0, 0.0, 0.0), enabled=True, stale=False)
RELEASED = JoyCommand(stale=False)
STALE = JoyCommand()
GRASP = JoyCommand(grasp=True, stale=False)
CANCEL = JoyCommand(cancel=True, stale=False)
GAZE_MOVE = GazeCommand(linear=(0.0, 0.02, 0.0), valid=True)
GAZE_CENTRED = GazeCommand(valid=True)


def test_motion_then_exactly_one_zero():
    a = TeleopArbiter()
    assert a.step(MOVE).twist == (0.05, 0.0, 0.0)
    assert a.step(HELD_STILL).twist == (0.0, 0.0, 0.0)      # deadman held: zeros keep coming
    assert a.step(HELD_STILL).source == "joystick"
    stop = a.step(STALE)
    assert stop.twist == (0.0, 0.0, 0.0) and stop.source == "stop"
    assert a.step(STALE).twist is None and a.step(RELEASED).twist is None


def test_grasp_stops_motion_and_silences_the_user():
    a = TeleopArbiter()
    a.step(MOVE)
    d = a.step(JoyCommand(linear=(0.05, 0, 0), enabled=True, grasp=True, stale=False))
    assert d.start_grasp and d.twist == (0.0, 0.0, 0.0)
    assert a.grasp_active
    for cmd in (MOVE, HELD_STILL, STALE, GRASP):
        d = a.step(cmd, GAZE_MOVE)
        assert d.twist is None and not d.start_grasp
    assert a.step(CANCEL).cancel_grasp


def test_after_a_grasp_the_deadman_must_be_released_once():
    a = TeleopArbiter()
    a.step(GRASP)
    a.grasp_finished()
    assert not a.grasp_active
    assert a.step(MOVE).twist is None                        # still held from before: ignored
    assert a.step(RELEASED).twist is None
    assert a.step(MOVE).twist == (0.05, 0.0, 0.0)


def test_gaze_moves_when_the_joystick_is_idle_and_dwell_grasps():
    a = TeleopArbiter()
    d = a.step(RELEASED, GAZE_MOVE)
    assert d.twist == (0.0, 0.02, 0.0) and d.source == "gaze"
    assert a.step(MOVE, GAZE_MOVE).source == "joystick"        # the deadman wins
    assert a.step(RELEASED, GAZE_CENTRED).source == "stop"
    assert a.step(RELEASED, GazeCommand(problem="nan")).twist is None
    assert a.step(RELEASED, GazeCommand(valid=True, grasp=True)).start_grasp


def test_cancel_without_a_grasp_does_nothing():
    d = TeleopArbiter().step(CANCEL)
    assert not d.cancel_grasp and d.twist is None


# ------------------------------------------------------------------ automatic wrist, grasp view
TURN = JoyCommand(linear=(0.0, 0.0, 0.02), enabled=True, wrist_rate=0.5, stale=False)
TOGGLE = JoyCommand(toggle_auto_wrist=True, stale=False)


def test_wrist_buttons_turn_the_wrist_only_with_auto_wrist_off():
    a = TeleopArbiter(auto_wrist=True)
    d = a.step(TURN)
    assert d.twist == (0.0, 0.0, 0.02) and d.wrist_rate == 0.0 and d.wrist_ignored
    d = a.step(TOGGLE)
    assert d.auto_wrist_changed and not a.auto_wrist
    assert d.source == "stop" and d.twist == (0.0, 0.0, 0.0) and d.wrist_rate == 0.0
    d = a.step(TURN)
    assert d.wrist_rate == 0.5 and not d.wrist_ignored and d.twist == (0.0, 0.0, 0.02)
    stop = a.step(RELEASED)
    assert stop.source == "stop" and stop.wrist_rate == 0.0
    d = a.step(JoyCommand(linear=(0.0, 0.0, 0.02), enabled=True, wrist_rate=-0.5,
                          toggle_auto_wrist=True, stale=False))
    assert a.auto_wrist and d.auto_wrist_changed and d.wrist_rate == 0.0 and d.wrist_ignored


def test_no_toggle_during_a_grasp_and_gaze_never_turns_the_wrist():
    a = TeleopArbiter(auto_wrist=False)
    a.step(GRASP)
    d = a.step(TOGGLE)
    assert not d.auto_wrist_changed and not a.auto_wrist
    a.grasp_finished()
    d = a.step(RELEASED, GAZE_MOVE)
    assert d.source == "gaze" and d.wrist_rate == 0.0


def test_a_grasp_with_nothing_in_view_is_refused_and_publishes_nothing():
    a = TeleopArbiter()
    assert a.step(MOVE).twist == (0.05, 0.0, 0.0)
    d = a.step(JoyCommand(linear=(0.05, 0, 0), enabled=True, grasp=True, stale=False),
               grasp_blocked="nothing in view: no result")
    assert d.refused == "nothing in view: no result" and d.twist is None and not d.start_grasp
    assert not a.grasp_active
    assert a.step(MOVE).twist == (0.05, 0.0, 0.0)                 # the user's drive goes on
    assert a.step(STALE).source == "stop"
    d = a.step(RELEASED, GazeCommand(valid=True, grasp=True), grasp_blocked="nothing in view")
    assert d.refused and not d.start_grasp and d.twist is None
    assert a.step(GRASP, grasp_blocked="").start_grasp


def test_grasp_view_needs_a_fresh_found_result():
    v = GraspView(timeout=0.5)
    assert v.problem(0.0).startswith(NOTHING_IN_VIEW)              # nothing received
    v.observe(True, 0.3, t=1.0)
    assert v.problem(1.2) == "" and v.problem(1.5) == ""
    assert "0.60 s old" in v.problem(1.6)
    v.observe(False, 0.0, t=2.0)                                   # driven off the object
    assert "found no object" in v.problem(2.0)
    v.observe(True, float("nan"), t=3.0)                           # a bad result is no view
    assert v.problem(3.0).startswith(NOTHING_IN_VIEW)
    v.observe(True, -1.2, t=4.0)
    assert v.problem(4.0) == ""
    for bad in (0.0, -1.0, float("inf")):
        with pytest.raises(ValueError):
            GraspView(timeout=bad)
