"""CameraInfo -> Intrinsics for the nodes (no ROS master): a calibrated message gives its
intrinsics; an uncalibrated or malformed one gives None and one throttled error saying why, never
an exception; and every node that needs intrinsics goes through it and keeps what it had."""
import importlib
import math
import threading

import numpy as np
import pytest

rospy = pytest.importorskip("rospy")
pytest.importorskip("sensor_msgs.msg")

from sensor_msgs.msg import CameraInfo  # noqa: E402

from fastorient.control.intrinsics import Intrinsics  # noqa: E402
from fastorient.ros.camera_info_conversion import LOG_PERIOD, intrinsics_from_camera_info  # noqa: E402

GOOD_K = [400.0, 0.0, 321.5, 0.0, 402.0, 239.5, 0.0, 0.0, 1.0]
NAN_K = [400.0, 0.0, math.nan, 0.0, 402.0, 239.5, 0.0, 0.0, 1.0]


def info(K=GOOD_K, width=640, height=480):
    return CameraInfo(width=width, height=height, distortion_model="plumb_bob", K=K)


#: (message, a word of the reason the log line must give)
BAD = {
    "K all zeros (uncalibrated)": (info(K=[0.0] * 9), "focal"),
    "4-element K": (info(K=[400.0, 0.0, 0.0, 402.0]), "9 elements"),
    "NaN in K": (info(K=NAN_K), "finite"),
    "zero width": (info(width=0), "size"),
}


@pytest.fixture
def errors(monkeypatch):
    """The (period, text) of every rospy.logerr_throttle; no other log level may be used."""
    calls = []
    monkeypatch.setattr(rospy, "logerr_throttle", lambda period, msg, *a, **k: calls.append((period, msg % a)))
    for level in ("logwarn_throttle", "loginfo_throttle", "logwarn", "logerr"):
        monkeypatch.setattr(rospy, level, lambda *a, _l=level, **k: pytest.fail(f"rospy.{_l} used"))
    return calls


def test_a_calibrated_camera_info_gives_its_intrinsics(errors):
    intr = intrinsics_from_camera_info(info(), "node_x")
    assert intr == Intrinsics(fx=400.0, fy=402.0, cx=321.5, cy=239.5, width=640, height=480)
    assert isinstance(intr.width, int) and isinstance(intr.height, int)
    assert errors == []


@pytest.mark.parametrize("case", list(BAD))
def test_a_bad_camera_info_gives_none_and_one_error_saying_why(errors, case):
    msg, reason = BAD[case]
    assert intrinsics_from_camera_info(msg, "node_x") is None
    assert len(errors) == 1
    period, text = errors[0]
    assert period == LOG_PERIOD == 5.0
    assert text.startswith("node_x: camera_info ignored: ")
    assert reason in text, text


@pytest.mark.parametrize("case", list(BAD))
def test_the_real_throttled_logger_does_not_raise_either(monkeypatch, case):
    monkeypatch.setattr(rospy.rostime, "_rostime_initialized", True)  # what init_node does
    assert intrinsics_from_camera_info(BAD[case][0], "node_x") is None


# --------------------------------------------------------------------- the nodes use it
def _auto_wrist(module):
    node = module.AutoWristNode.__new__(module.AutoWristNode)
    node._lock, node.intrinsics, node.image_size = threading.Lock(), None, None
    return node, lambda: None if node.intrinsics is None and node.image_size is None else \
        (node.intrinsics, node.image_size)


def _servo(module):
    node = module.ServoNode.__new__(module.ServoNode)
    node._intrinsics = None
    return node, lambda: node._intrinsics


def _grasp(module):
    node = module.GraspInputs()
    node._intrinsics = None
    return node, lambda: node._intrinsics


def _gaze_teleop(module):
    node = module.GazeTeleopNode.__new__(module.GazeTeleopNode)
    node._lock, node._camera = threading.Lock(), None
    return node, lambda: None if node._camera is None else \
        (node._camera[0].tolist(), node._camera[1], node._camera[2])


GOOD_INTR = Intrinsics(400.0, 402.0, 321.5, 239.5, 640, 480)
NODES = {  # name in the log: (its module, make (node, what it stored), callback, what a good info stores)
    "auto_wrist_node": ("auto_wrist_node", _auto_wrist, "_on_info", (GOOD_INTR, (640, 480))),
    "servo_node": ("servo_node", _servo, "_on_info", GOOD_INTR),
    "grasp_supervisor": ("grasp_inputs", _grasp, "_on_info", GOOD_INTR),
    "gaze_teleop_node": ("gaze_teleop_node", _gaze_teleop, "_on_camera_info",
                         (np.reshape(GOOD_K, (3, 3)).tolist(), 640, 480)),
}


@pytest.mark.parametrize("name", list(NODES))
def test_each_node_stores_a_good_camera_info_and_keeps_it_over_a_bad_one(errors, monkeypatch, name):
    pytest.importorskip("fastorient.msg", reason="messages not built or devel space not sourced (make test does both)")
    module_name, make, callback, expected = NODES[name]
    module = importlib.import_module(f"fastorient.ros.{module_name}")
    used = []
    monkeypatch.setattr(module, "intrinsics_from_camera_info",
                        lambda msg, node: used.append(node) or intrinsics_from_camera_info(msg, node))
    node, stored = make(module)
    on_info = getattr(node, callback)
    for case in BAD:
        on_info(BAD[case][0])
    assert stored() is None, "a bad camera_info was stored"
    on_info(info())
    assert stored() == expected
    on_info(BAD["K all zeros (uncalibrated)"][0])
    assert stored() == expected, "a bad camera_info replaced a good one"
    assert used == [name] * (len(BAD) + 2)
    assert len(errors) == len(BAD) + 1 and all(text.startswith(f"{name}: camera_info ignored: ") for _, text in errors)
