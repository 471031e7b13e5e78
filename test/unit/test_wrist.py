"""Wrist rules: shortest rotation, symmetry by pi, no flip across +-90 deg, limits, no-motion cases."""
import math

import pytest

from fastorient.control.wrist import WristLimits, wrist_step, wrist_target
from fastorient.vision.axial import wrap_axial

R = math.radians


def test_rotates_against_the_gripper_angle_shortest_way():
    cmd = wrist_target(0.5, R(30))
    assert cmd.move and cmd.reason == "rotate"
    assert cmd.target == pytest.approx(0.5 - R(30))
    cmd = wrist_target(0.0, R(-80))
    assert cmd.rotation == pytest.approx(R(80))


def test_image_sign_flips_direction():
    assert wrist_target(0.0, R(30), image_sign=-1.0).rotation == pytest.approx(R(30))


def test_never_more_than_a_quarter_turn_without_history():
    for deg in range(-89, 91, 7):
        cmd = wrist_target(1.0, R(deg))
        assert abs(cmd.rotation) <= math.pi / 2 + 1e-9


def test_no_flip_when_estimate_crosses_90():
    first = wrist_target(0.0, R(89))
    assert first.target == pytest.approx(R(-89))
    # The same axis seen as -89 deg (an image taken before the wrist moved): 2 deg away, not 178.
    second = wrist_target(0.0, R(-89), previous_target=first.target)
    assert second.target == pytest.approx(R(-91))
    assert abs(second.target - first.target) == pytest.approx(R(2))
    # Without the history it would have been the 178 deg jump.
    assert abs(wrist_target(0.0, R(-89)).target - first.target) == pytest.approx(R(178))


def test_symmetric_by_pi_and_within_limits():
    lim = WristLimits(lower=-R(100), upper=R(100))
    cmd = wrist_target(R(90), R(-60), limits=lim)  # shortest would be 150 deg > limit
    assert cmd.move and lim.lower <= cmd.target <= lim.upper
    assert cmd.target == pytest.approx(R(150 - 180))


def test_no_target_in_limits_means_no_motion():
    lim = WristLimits(lower=-R(10), upper=R(10))
    cmd = wrist_target(0.0, R(45), limits=lim)
    assert not cmd.move and cmd.reason == "limits" and cmd.target == 0.0


@pytest.mark.parametrize("kwargs,reason", [
    ({"found": False}, "not_found"),
    ({"is_round": True}, "round"),
    ({"gripper_angle": float("nan")}, "invalid"),
    ({"gripper_angle": R(0.5)}, "aligned"),
    ({"previous_target": float("inf")}, "invalid"),
])
def test_no_motion_cases(kwargs, reason):
    args = {"current": 0.7, "gripper_angle": R(40)}
    args.update(kwargs)
    cmd = wrist_target(**args)
    assert not cmd.move and cmd.reason == reason
    assert cmd.target == 0.7 and cmd.rotation == 0.0


def test_wrist_rules_use_the_axial_wrap():
    # The gripper angle is wrapped with the project's one axial wrap (-90 deg is +90 deg), so
    # the same axis given either way, or a half turn on, gives the same target.
    assert wrap_axial(-math.pi / 2) == math.pi / 2
    for current in (0.3, -2.0):
        targets = {wrist_target(current, g).target
                   for g in (math.pi / 2, -math.pi / 2, 3 * math.pi / 2)}
        assert max(targets) - min(targets) < 1e-12


def test_step_respects_velocity_limit_and_arrives():
    lim = WristLimits(max_velocity=math.pi)
    assert wrist_step(0.0, 1.0, 0.1, lim) == pytest.approx(0.1 * math.pi)
    assert wrist_step(0.0, -1.0, 0.1, lim) == pytest.approx(-0.1 * math.pi)
    assert wrist_step(0.95, 1.0, 0.1, lim) == pytest.approx(1.0)
    assert wrist_step(0.0, 100.0, 10.0, lim) == pytest.approx(2 * math.pi)  # clipped to the limit
    with pytest.raises(ValueError):
        wrist_step(0.0, 1.0, 0.0)
    with pytest.raises(ValueError):
        WristLimits(lower=1.0, upper=0.0)
