"""Property-based fuzzing of sensor_msgs/Image -> RGB (ros/image_conversion.py; hypothesis, issue 13).

Whatever the header says and whatever the data holds, image_to_rgb either returns exactly the
pixels the header describes or raises ImageRejected -- never another exception, never a read
past the data -- and valid rgb8/bgr8 frames, padded rows included, come out unchanged.
"""
from types import SimpleNamespace

import numpy as np
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays

from fastorient.ros.image_conversion import SUPPORTED_ENCODINGS, ImageRejected, image_to_rgb

ENCODINGS = ["rgb8", "bgr8", "mono8", "mono16", "rgba8", "bgra8", "rgb16", "bgr16", "8UC1", "8UC3",
             "8UC4", "16UC1", "32FC1", "64FC3", "bayer_rggb8", "yuv422", "RGB8", " rgb8", "", "jpeg"]
U32 = st.integers(0, 2 ** 32 - 1)
small = st.integers(0, 40)


def expected(h, w, step, data, encoding):
    """The pixels a valid header describes, read independently of the module under test."""
    rows = np.frombuffer(bytes(data), np.uint8)[: h * step].reshape(h, step)[:, : w * 3].reshape(h, w, 3)
    return rows[..., ::-1] if encoding == "bgr8" else rows


@settings(max_examples=250, deadline=None)
@given(h=st.one_of(small, U32), w=st.one_of(small, U32), step=st.one_of(st.integers(0, 200), U32),
       encoding=st.one_of(st.sampled_from(ENCODINGS), st.text(max_size=12)),
       data=st.binary(max_size=4000), max_pixels=st.sampled_from([10, 3840 * 2160]))
def test_any_header_and_data_are_converted_exactly_or_rejected(h, w, step, encoding, data, max_pixels):
    msg = SimpleNamespace(height=h, width=w, step=step, encoding=encoding, data=data)
    try:
        rgb = image_to_rgb(msg, max_pixels)
    except ImageRejected as err:
        assert str(err)  # a reason, always
        return
    assert encoding in SUPPORTED_ENCODINGS and 0 < h * w <= max_pixels
    assert step >= w * 3 and len(data) == h * step
    assert rgb.shape == (h, w, 3) and rgb.dtype == np.uint8 and rgb.flags.c_contiguous
    np.testing.assert_array_equal(rgb, expected(h, w, step, data, encoding))


@settings(max_examples=150, deadline=None)
@given(pixels=arrays(np.uint8, st.tuples(st.integers(1, 24), st.integers(1, 24), st.just(3))),
       pad=st.integers(0, 9), encoding=st.sampled_from(SUPPORTED_ENCODINGS), cut=st.integers(-3, 3))
def test_valid_frames_round_trip_and_truncated_ones_are_rejected(pixels, pad, encoding, cut):
    h, w = pixels.shape[:2]
    stored = pixels[..., ::-1] if encoding == "bgr8" else pixels
    rows = np.zeros((h, w * 3 + pad), np.uint8)
    rows[:, : w * 3] = stored.reshape(h, -1)
    data = rows.tobytes()
    data = data[:len(data) + cut] if cut < 0 else data + b"\x00" * cut
    msg = SimpleNamespace(height=h, width=w, step=w * 3 + pad, encoding=encoding, data=data)
    if cut:
        try:
            image_to_rgb(msg)
        except ImageRejected as err:
            assert "bytes but height * step" in str(err)
        else:
            raise AssertionError("a frame whose data length is not height * step was accepted")
    else:
        np.testing.assert_array_equal(image_to_rgb(msg), pixels)


@settings(max_examples=100, deadline=None)
@given(values=st.integers(1, 16).flatmap(
    lambda n: st.lists(st.integers(-300, 600), min_size=3 * n, max_size=3 * n)))
def test_data_given_as_a_list_of_ints_is_checked(values):
    # whole pixels by construction: an assume() on the length rejected two lists in three, and
    # hypothesis's filter health check failed the test now and then
    msg = SimpleNamespace(height=1, width=len(values) // 3, step=len(values), encoding="rgb8", data=values)
    try:
        rgb = image_to_rgb(msg)
    except ImageRejected as err:
        assert "not a sequence of bytes" in str(err)
        assert any(v < 0 or v > 255 for v in values)
    else:
        assert all(0 <= v <= 255 for v in values)
        assert rgb.ravel().tolist() == values
