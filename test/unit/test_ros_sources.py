"""camera_node's frame sources and fastorient_node's parameter mapping (no ROS master).

The device tests use a fake cv2.VideoCapture so that unplugging and re-plugging a camera can
be played without hardware.
"""
import dataclasses
import os

import cv2
import numpy as np
import pytest

from fastorient import Params
from fastorient.ros.frame_source import (DeviceSource, EndOfSource, ImageListSource, SourceError,
                                         VideoFileSource, open_source)
from fastorient.ros.param_conversion import field_names, params_from, to_ros_value


def _frames(n, h=24, w=32):
    return [np.full((h, w, 3), 10 * (i + 1), np.uint8) for i in range(n)]


def _write_images(folder, frames, ext=".png"):
    os.makedirs(folder, exist_ok=True)
    for i, f in enumerate(frames):
        cv2.imwrite(os.path.join(folder, f"frame_{i:03d}{ext}"), f)


def test_folder_plays_in_name_order_and_loops(tmp_path):
    frames = _frames(3)
    _write_images(str(tmp_path), frames)
    (tmp_path / "notes.txt").write_text("not an image")
    src = open_source(str(tmp_path), loop=True, rate=12)
    assert isinstance(src, ImageListSource) and len(src) == 3 and src.native_rate == 12
    got = [int(src.read()[0, 0, 0]) for _ in range(7)]
    assert got == [10, 20, 30, 10, 20, 30, 10]


def test_folder_without_loop_ends(tmp_path):
    _write_images(str(tmp_path), _frames(2))
    src = open_source(str(tmp_path), loop=False)
    src.read(), src.read()
    with pytest.raises(EndOfSource):
        src.read()


def test_glob_and_unreadable_files_are_skipped(tmp_path):
    _write_images(str(tmp_path), _frames(2))
    (tmp_path / "frame_001b.png").write_bytes(b"garbage, not a PNG")
    src = open_source(str(tmp_path / "frame_*.png"), loop=False)
    assert len(src) == 3
    assert src.skipped == {str(tmp_path / "frame_001b.png")}
    assert [int(src.read()[0, 0, 0]) for _ in range(2)] == [10, 20]


@pytest.mark.parametrize("make, reason", [
    (lambda p: str(p / "missing"), "does not exist"),
    (lambda p: str(p / "none_*.png"), "matches no file"),
    (lambda p: str(p), "holds no image"),
    (lambda p: (p / "bad.png").write_bytes(b"xx") and str(p), "none of the 1 images"),
    (lambda p: (p / "clip.avi").write_bytes(b"not a video") and str(p / "clip.avi"), "cannot open video file"),
    (lambda p: "", "~source is empty"),
])
def test_missing_or_unreadable_source_is_named(tmp_path, make, reason):
    spec = make(tmp_path)
    with pytest.raises(SourceError, match=reason) as err:
        open_source(spec)
    assert spec in str(err.value)


def test_video_file_plays_and_loops(tmp_path):
    path = str(tmp_path / "clip.avi")
    writer = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*"MJPG"), 25, (32, 24))
    for f in _frames(3):
        writer.write(f)
    writer.release()
    src = open_source(path, loop=True)
    assert isinstance(src, VideoFileSource) and src.native_rate == pytest.approx(25)
    levels = [int(src.read()[0, 0, 0]) for _ in range(4)]
    assert [abs(a - b) <= 3 for a, b in zip(levels, [10, 20, 30, 10])] == [True] * 4
    once = open_source(path, loop=False)
    for _ in range(3):
        once.read()
    with pytest.raises(EndOfSource):
        once.read()


class _FakeCamera:
    """A cv2.VideoCapture stand-in: plugged in or not, and delivering a fixed frame."""

    plugged = True
    reads_before_unplug = None

    def __init__(self, device, api):
        self.device, self.api = device, api
        self.props = {}
        self.open = type(self).plugged

    def isOpened(self):
        return self.open

    def set(self, prop, value):
        self.props[prop] = value
        return True

    def get(self, prop):
        return self.props.get(prop, 0)

    def read(self):
        cls = type(self)
        if cls.reads_before_unplug is not None:
            if cls.reads_before_unplug == 0:
                cls.plugged = False
            cls.reads_before_unplug -= 1
        if not (self.open and cls.plugged):
            return False, None
        return True, np.zeros((480, 640, 3), np.uint8)

    def release(self):
        self.open = False


def test_device_specs():
    assert isinstance(open_source("0"), DeviceSource)
    assert open_source("2").name == "/dev/video2"
    assert open_source("/dev/video7").name == "/dev/video7"


def test_absent_device_path_is_reported_not_raised():
    src = DeviceSource("/dev/video_fastorient_absent", capture_factory=_FakeCamera)
    assert not src.open()
    assert "does not exist" in src.reason and src.lost


def test_device_lost_and_back():
    cam = type("Cam", (_FakeCamera,), {"plugged": True, "reads_before_unplug": 2})
    src = DeviceSource(0, 640, 480, 60, capture_factory=cam)
    assert src.open() and not src.lost
    assert src._cap.api == cv2.CAP_V4L2
    assert src._cap.props[cv2.CAP_PROP_FRAME_WIDTH] == 640
    assert src._cap.props[cv2.CAP_PROP_FPS] == 60
    assert src.read() is not None and src.read() is not None
    assert src.read() is None  # unplugged during the third read
    assert src.lost and "unplugged" in src.reason
    assert not src.open() and "cannot open /dev/video0" in src.reason  # still unplugged
    cam.plugged, cam.reads_before_unplug = True, None
    assert src.open() and src.read() is not None and not src.lost


# ----------------------------------------------------------------------------- Params mapping
def test_every_params_field_round_trips_through_ros_values():
    base = Params()
    ros = {name: to_ros_value(name, getattr(base, name)) for name in field_names()}
    assert all(isinstance(v, (bool, int, float, str)) for v in ros.values())
    assert params_from(ros) == base
    assert ros["dark_gray_range"] == "95, 125" and ros["work_scale"] == 0.0


def test_ros_values_are_converted_to_field_types():
    p = params_from({"mode": "paper", "dark_gray_range": [90, 130], "paint_colour": "1, 2, 3",
                     "work_scale": 0.75, "min_area_fraction": 0, "open_kernel": 3.0,
                     "max_age": 9.0, "groups": {}})
    assert p.mode == "paper" and p.dark_gray_range == (90, 130) and p.paint_colour == (1, 2, 3)
    assert p.work_scale == 0.75 and p.open_kernel == 3 and isinstance(p.min_area_fraction, float)
    assert params_from({"work_scale": 0}).work_scale is None
    for value, switch in ((False, False), ("false", False), ("Off", False), (0, False),
                          (True, True), ("true", True), (1, True)):
        assert params_from({"learned_cue": value}).learned_cue is switch


@pytest.mark.parametrize("values, name", [
    ({"mode": "fast"}, "mode"),
    ({"dark_gray_range": "95"}, "dark_gray_range"),
    ({"paint_colour": "1, 2, x"}, "paint_colour"),
    ({"dark_gray_range": "130, 95"}, "dark_gray_range"),
    ({"open_kernel": 2.5}, "open_kernel"),
    ({"learned_cue": "maybe"}, "learned_cue"),
    ({"learned_cue": 2}, "learned_cue"),
])
def test_bad_ros_values_name_the_field(values, name):
    with pytest.raises(ValueError, match=name):
        params_from(values)


def test_cfg_lists_every_params_field_with_its_default():
    """The dynamic_reconfigure config generated from cfg/FastOrient.cfg follows fastorient.Params:
    every field, under its own name, with the library's default (needs the built devel space)."""
    cfg = pytest.importorskip("fastorient.cfg.FastOrientConfig",
                              reason="dynamic_reconfigure config not built (run make build)")
    entries = cfg.defaults
    base = Params()
    for f in dataclasses.fields(Params):
        assert f.name in entries, f"cfg/FastOrient.cfg lacks Params.{f.name}"
        want = to_ros_value(f.name, getattr(base, f.name))
        assert entries[f.name] == pytest.approx(want) if isinstance(want, float) else entries[f.name] == want, f.name
    assert {"max_age", "max_pixels", "estimate_timeout"} <= set(entries)
