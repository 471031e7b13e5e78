"""camera_node's calibration handling without a master: an uncalibrated camera_info of the frame
size when the calibration is missing or bad, and set_camera_info (check, use at once, store)."""
import threading

import pytest

pytest.importorskip("rospy")
pytest.importorskip("sensor_msgs.msg")

from sensor_msgs.msg import CameraInfo  # noqa: E402
from sensor_msgs.srv import SetCameraInfoRequest  # noqa: E402

from fastorient.ros import camera_node  # noqa: E402
from fastorient.ros.camera_info import (DEFAULT_URL, calibration_url, check_camera_name,  # noqa: E402
                                        expand_url, load_calibration)

GOOD_K = [400.0, 0.0, 320.0, 0.0, 401.0, 240.0, 0.0, 0.0, 1.0]


def node_at(url, name="cam_a"):
    """A CameraNode with only its calibration state (no source, no publishers)."""
    node = camera_node.CameraNode.__new__(camera_node.CameraNode)
    node.camera_name, node.url = name, url
    node._calib_lock, node._info_cache = threading.Lock(), {}
    node.calibration = node._load_calibration()
    return node


def info(K=GOOD_K, width=640, height=480):
    return CameraInfo(width=width, height=height, distortion_model="plumb_bob", D=[0.01, 0.0, 0.0, 0.0, 0.0],
                      K=K, R=[1, 0, 0, 0, 1, 0, 0, 0, 1], P=K[:3] + [0] + K[3:6] + [0] + K[6:] + [0])


def test_the_url_is_camera_info_url_then_the_alias_then_camera_info_managers_default():
    assert calibration_url("file:///a.yaml", "/b.yaml") == "file:///a.yaml"
    assert calibration_url(None, "/b.yaml") == "/b.yaml"
    assert calibration_url(None, None) == calibration_url("", "") == DEFAULT_URL
    assert camera_node.PARAMS["camera_info_url"].default is None  # the default lives in camera_info only


@pytest.mark.parametrize("name", ["", "a b", "cam/1", "kamera-1", "é"])
def test_camera_names_follow_camera_info_managers_rule(name):
    with pytest.raises(ValueError):
        check_camera_name(name)
    check_camera_name("wrist_cam_2")


@pytest.mark.parametrize("content", [None, "image_width: [oops\n", "image_width: 640\n"])
def test_a_missing_or_bad_calibration_gives_an_uncalibrated_info_of_the_frame_size(tmp_path, content):
    path = tmp_path / "c.yaml"
    if content is not None:
        path.write_text(content)
    node = node_at(f"file://{path}")
    assert node.calibration is None
    msg = node._camera_info(320, 200)
    assert (msg.width, msg.height) == (320, 200)
    assert list(msg.K) == [0.0] * 9 and list(msg.P) == [0.0] * 12 and list(msg.D) == []


def test_set_camera_info_uses_and_stores_the_calibration(tmp_path, monkeypatch):
    monkeypatch.setenv("ROS_HOME", str(tmp_path))
    node = node_at(expand_url("", "cam_a"))
    assert node.calibration is None and node._camera_info(640, 480).K[0] == 0.0
    resp = node._set_camera_info(SetCameraInfoRequest(camera_info=info()))
    assert resp.success, resp.status_message
    assert list(node._camera_info(640, 480).K) == GOOD_K  # the cache was cleared: used at once
    assert node._camera_info(320, 240).K[0] == pytest.approx(200.0)  # and scaled to other sizes
    stored = load_calibration(str(tmp_path / "camera_info" / "cam_a.yaml"))
    assert stored.K == GOOD_K and stored.camera_name == "cam_a" and (stored.width, stored.height) == (640, 480)
    assert node_at(expand_url("", "cam_a")).calibration.K == GOOD_K  # a restart loads it


@pytest.mark.parametrize("bad", [info(K=[0.0] * 9), info(width=0), info(K=[float("nan")] + GOOD_K[1:])])
def test_set_camera_info_refuses_a_bad_camera_info_and_keeps_the_old_one(tmp_path, bad):
    path = tmp_path / "c.yaml"
    node = node_at(f"file://{path}")
    assert node._set_camera_info(SetCameraInfoRequest(camera_info=info())).success
    before = path.read_text()
    resp = node._set_camera_info(SetCameraInfoRequest(camera_info=bad))
    assert not resp.success and resp.status_message.startswith("invalid camera info")
    assert list(node._camera_info(640, 480).K) == GOOD_K and path.read_text() == before


def test_a_calibration_that_cannot_be_stored_is_used_and_reported(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    node = node_at(f"file://{blocker}/sub/c.yaml")
    resp = node._set_camera_info(SetCameraInfoRequest(camera_info=info()))
    assert not resp.success and "Error storing camera calibration" in resp.status_message
    assert list(node._camera_info(640, 480).K) == GOOD_K
