"""How far the camera may go along its optical axis before the gripper meets the table."""
import math

import numpy as np
import pytest

from fastorient.control.gripper_geometry import gripper_corners, insert_limit
from fastorient.sim import urdf_model as u

DOWN = np.column_stack([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])


def test_looking_straight_down_the_fingertips_stop_at_the_margin():
    tip = u.PALM_Z + u.FINGER_LENGTH - u.CAMERA_Z  # fingertips ahead of the camera
    limit = insert_limit([0.0, 0.0, 0.30], DOWN, 0.0, margin=0.002)
    assert limit == pytest.approx(0.30 - tip - 0.002)


def test_a_tilted_camera_travels_farther_along_its_axis_and_a_level_one_is_unbounded():
    tilt = math.radians(30)
    rot = np.column_stack([[1.0, 0.0, 0.0], [0.0, -math.cos(tilt), -math.sin(tilt)],
                           [0.0, math.sin(tilt), -math.cos(tilt)]])
    assert insert_limit([0, 0, 0.3], rot, 0.0) > insert_limit([0, 0, 0.3], DOWN, 0.0)
    level = np.column_stack([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
    assert insert_limit([0, 0, 0.3], level, 0.0) == math.inf


def test_never_negative_and_open_fingers_are_the_widest():
    assert insert_limit([0, 0, 0.05], DOWN, 0.0) == 0.0
    fingers = slice(0, 16)  # the palm comes after them
    assert np.ptp(gripper_corners(u.FINGER_TRAVEL)[fingers, 0]) > np.ptp(gripper_corners(0.0)[fingers, 0])
