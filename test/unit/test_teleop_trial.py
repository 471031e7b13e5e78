"""The lock-step teleoperated trial (fastorient.eval.teleop_trial): the scripted user at the pad,
automatic wrist control on and off, on the simulator (no ROS)."""
import math

import pytest

from fastorient.eval.teleop_trial import offset_start, run_teleop_trial, user_percept


@pytest.fixture(scope="module")
def world():
    from fastorient.sim.world import SimWorld
    w = SimWorld()
    yield w
    w.close()


def test_the_percept_is_what_the_camera_sees(world):
    world.reset("banana", "beige", "top", yaw=-1.1, seed=5)
    p = user_percept(world, 0.0, "idle")
    assert p.visible and math.hypot(*p.offset) < 0.05 and abs(p.distance - 0.35) < 0.01
    assert abs(math.degrees(p.wrist_error)) > 30                     # far from aligned at the start
    assert offset_start(world, 0.05, 0.0)
    q = user_percept(world, 0.1, "idle")
    assert q.offset[0] < p.offset[0] - 0.2                           # camera right: object left


@pytest.mark.parametrize("auto", [True, False])
def test_the_scripted_user_grasps_with_and_without_automatic_wrist_control(world, auto):
    r = run_teleop_trial(world, "banana", "beige", "top", seed=5, yaw=-1.1, auto_wrist=auto, user_seed=1,
                         start_offset=(0.04, -0.03), max_time=45.0)
    assert r.success and r.end == "lifted", r
    assert r.start_offset_m == (0.04, -0.03)
    assert r.first_press_s is not None and r.lift_time_s > r.first_press_s
    assert r.wrist_error_at_press_deg <= 10.0                        # aligned before the press
    assert r.presses_grasp == r.grasp_presses == 1 and r.refused == 0
    assert r.stick_onsets >= 1 and r.presses_deadman >= 1
    if auto:
        assert r.presses_wrist == 0                                  # the wrist turned by itself
    else:
        assert r.presses_wrist >= 1
    assert r.inputs == r.stick_onsets + r.button_presses


def test_the_same_seeds_give_the_same_trial(world):
    a = run_teleop_trial(world, "red_bottle", "white", "angulated", seed=8, auto_wrist=False, user_seed=2,
                         max_time=6.0).to_dict()
    b = run_teleop_trial(world, "red_bottle", "white", "angulated", seed=8, auto_wrist=False, user_seed=2,
                         max_time=6.0).to_dict()
    for key in ("wall_time_s",):
        a.pop(key), b.pop(key)
    assert a == b
