"""sim_node's request checks and message numbers (fastorient.ros.sim_commands) and the tf
quaternion conversions (fastorient.ros.pose_conversion), no master."""
import math

import numpy as np
import pytest

from fastorient.ros.pose_conversion import quaternion_to_rot, rot_to_quaternion
from fastorient.ros.sim_commands import CommandRejected, check_motion, pinhole_matrices


def test_reach_is_the_one_motion():
    assert check_motion("reach", 0.75) == 0.75
    assert check_motion(" REACH ", 0) == 0.0
    assert check_motion("REACH", 1) == 1.0


@pytest.mark.parametrize("kind, value, words", [
    ("REACH", 1.5, r"\[0, 1\]"),
    ("REACH", -0.1, r"\[0, 1\]"),
    ("REACH", math.nan, r"\[0, 1\]"),
    ("LIFT", 0.1, "robot interface"),
    ("CLOSE_GRIPPER", 0.0, "robot interface"),
    ("ROTATE_WRIST", 0.3, "only REACH"),
    ("FLY", 0.0, "only REACH"),
])
def test_other_motions_and_bad_values_refused(kind, value, words):
    with pytest.raises(CommandRejected, match=words):
        check_motion(kind, value)


def _rot(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


@pytest.mark.parametrize("axis, angle", [((0, 0, 1), 0.3), ((1, 0, 0), math.pi), ((1, 2, -1), 2.5),
                                         ((0, 1, 0), -3.0)])
def test_quaternion_matches_axis_angle(axis, angle):
    q = rot_to_quaternion(_rot(axis, angle))
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    expect = np.concatenate([a * math.sin(angle / 2), [math.cos(angle / 2)]])
    if expect[3] < 0:
        expect = -expect
    assert abs(abs(np.dot(q, expect)) - 1) < 1e-9
    assert q[3] >= 0


def test_pinhole_matrices():
    k = [[500.0, 0, 319.5], [0, 500.0, 239.5], [0, 0, 1]]
    K, D, R, P = pinhole_matrices(k)
    assert K == [500.0, 0, 319.5, 0, 500.0, 239.5, 0, 0, 1]
    assert D == [0.0] * 5 and R == [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]
    assert P == [500.0, 0, 319.5, 0, 0, 500.0, 239.5, 0, 0, 0, 1, 0]
    with pytest.raises(ValueError):
        pinhole_matrices([[0, 0, 1], [0, 0, 1], [0, 0, 1]])


@pytest.mark.parametrize("axis, angle", [((0, 0, 1), 0.3), ((1, 1, 0), 2.0), ((0, 1, 0), -2.9)])
def test_quaternion_round_trip(axis, angle):
    rot = _rot(axis, angle)
    np.testing.assert_allclose(quaternion_to_rot(rot_to_quaternion(rot)), rot, atol=1e-12)
