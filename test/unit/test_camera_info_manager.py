"""camera_info_manager's conventions in ros/camera_info.py: URL substitutions, the default URL,
writing a calibration (set_camera_info) and the uncalibrated CameraInfo."""
import math
import os

import pytest

pytest.importorskip("sensor_msgs.msg")
from sensor_msgs.msg import CameraInfo  # noqa: E402

from fastorient.ros.camera_info import (DEFAULT_URL, CalibrationError, calibration_from_camera_info,  # noqa: E402
                                        expand_url, is_calibrated, load_calibration, save_calibration,
                                        to_camera_info, uncalibrated)


def info(fx=500.0, width=640, height=480):
    msg = CameraInfo(width=width, height=height, distortion_model="plumb_bob")
    msg.K = [fx, 0, 320, 0, fx, 240, 0, 0, 1]
    msg.D = [0.1, -0.2, 0.001, 0.002, 0.0]
    msg.R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
    msg.P = [fx, 0, 320, 0, 0, fx, 240, 0, 0, 0, 1, 0]
    return msg


def test_substitutions_and_default(monkeypatch, tmp_path):
    monkeypatch.setenv("ROS_HOME", str(tmp_path))
    assert expand_url("", "wrist") == f"file://{tmp_path}/camera_info/wrist.yaml"
    assert DEFAULT_URL == "file://${ROS_HOME}/camera_info/${NAME}.yaml"
    assert expand_url("file:///calib/${NAME}_640.yaml", "ps3eye") == "file:///calib/ps3eye_640.yaml"
    assert expand_url("package://fastorient/config/x.yaml", "") == "package://fastorient/config/x.yaml"
    monkeypatch.delenv("ROS_HOME")
    assert expand_url("file://${ROS_HOME}/c.yaml", "a") == f"file://{os.path.expanduser('~')}/.ros/c.yaml"


@pytest.mark.parametrize("url,name", [("file:///x/${USER}.yaml", "a"), ("file:///x/${NAME}.yaml", "")])
def test_bad_substitutions_are_named(url, name):
    with pytest.raises(CalibrationError, match="camera_info_url"):
        expand_url(url, name)


def test_save_then_load_round_trip(tmp_path):
    calib = calibration_from_camera_info(info(fx=612.5), "wrist")
    url = f"file://{tmp_path}/camera_info/wrist.yaml"    # the folder does not exist yet
    path = save_calibration(url, calib)
    back = load_calibration(url)
    assert path == back.path and os.path.isfile(path)
    assert (back.width, back.height, back.camera_name) == (640, 480, "wrist")
    assert back.K == pytest.approx(calib.K) and back.D == pytest.approx(calib.D)
    assert back.P == pytest.approx(calib.P) and back.R == pytest.approx(calib.R)
    assert not [f for f in os.listdir(os.path.dirname(path)) if ".tmp" in f]


def test_unwritable_is_a_calibration_error(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    if os.access(ro, os.W_OK):
        pytest.skip("running as a user who can write anywhere (root)")
    with pytest.raises(CalibrationError, match="cannot write"):
        save_calibration(str(ro / "c.yaml"), calibration_from_camera_info(info(), "c"))


@pytest.mark.parametrize("change", [
    dict(width=0), dict(fx=0.0), dict(fx=math.nan),
])
def test_bad_camera_info_is_refused(change):
    kw = {"fx": change.get("fx", 500.0), "width": change.get("width", 640)}
    with pytest.raises(CalibrationError):
        calibration_from_camera_info(info(**kw), "c")


def test_wrong_matrix_length_is_refused():
    msg = info()
    msg.P = [1.0] * 9
    with pytest.raises(CalibrationError, match="P must be 12"):
        calibration_from_camera_info(msg, "c")


def test_uncalibrated_camera_info_has_zero_intrinsics():
    calib = uncalibrated(320, 240, "wrist")
    assert not is_calibrated(calib)
    msg = to_camera_info(calib, None, 640, 480)
    assert (msg.width, msg.height) == (640, 480)
    assert list(msg.K) == [0.0] * 9 and list(msg.P) == [0.0] * 12
