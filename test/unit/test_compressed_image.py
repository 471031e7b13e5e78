"""sensor_msgs/CompressedImage -> RGB (ros/compressed_image.py): the same array and the same
refusals as the raw path, and garbage bytes always give ImageRejected (hypothesis), never a crash."""
from types import SimpleNamespace

import cv2
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from fastorient.ros.compressed_image import (
    compressed_to_rgb, decoder_for, image_size, rgb_to_compressed, source_encoding)
from fastorient.ros.image_conversion import ImageRejected, image_to_rgb


def scene(h=60, w=80):
    """A colour image with smooth regions (JPEG keeps it close)."""
    rgb = np.zeros((h, w, 3), np.uint8)
    rgb[:] = (200, 180, 150)
    rgb[10:40, 20:70] = (220, 30, 30)
    rgb[45:55, 5:30] = (20, 40, 200)
    return rgb


def encoded(img_bgr_or_grey, ext, fmt="jpeg"):
    ok, buf = cv2.imencode(ext, img_bgr_or_grey)
    assert ok
    return SimpleNamespace(format=fmt, data=buf.tobytes())


@pytest.mark.parametrize("encoding", ["rgb8", "bgr8"])
def test_png_round_trip_is_exact_and_matches_the_raw_path(encoding):
    rgb = scene()
    msg = rgb_to_compressed(rgb, codec="png", encoding=encoding)
    assert msg.format == f"{encoding}; png compressed bgr8"
    out = compressed_to_rgb(msg)
    assert out.dtype == np.uint8 and out.shape == rgb.shape and out.flags.writeable
    np.testing.assert_array_equal(out, rgb)
    raw = SimpleNamespace(height=60, width=80, step=240, encoding="rgb8", data=rgb.tobytes())
    np.testing.assert_array_equal(out, image_to_rgb(raw))


def test_jpeg_round_trip_keeps_the_colours():
    rgb = scene()
    msg = rgb_to_compressed(rgb, codec="jpeg", quality=95)
    assert msg.format == "rgb8; jpeg compressed bgr8" and bytes(msg.data[:2]) == b"\xff\xd8"
    out = compressed_to_rgb(msg)
    assert out.shape == rgb.shape
    assert np.abs(out.astype(int) - rgb).mean() < 3.0
    assert out[25, 45, 0] > 180 and out[25, 45, 2] < 80  # red stays red: channels not swapped


@pytest.mark.parametrize("fmt", ["jpeg", "png", "", "rgb8; jpeg compressed bgr8", "bgr8; png compressed bgr8",
                                 "bgr8; jpeg compressed rgb8"])
def test_every_format_the_plugin_writes_is_read_by_the_data(fmt):
    bgr = cv2.cvtColor(scene(), cv2.COLOR_RGB2BGR)
    for ext in (".png", ".jpg"):
        out = compressed_to_rgb(encoded(bgr, ext, fmt))
        assert out.shape == (60, 80, 3) and out[25, 45, 0] > 180


@pytest.mark.parametrize("fmt, words", [
    ("mono8; jpeg compressed mono8", "single-channel"), ("rgb16; png compressed bgr16", "16-bit"),
    ("rgba8; png compressed bgra8", "4-channel"), ("32FC1; compressedDepth png", "compressedDepth"),
    ("16UC1; compressedDepth", "compressedDepth"), ("yuv422; jpeg compressed bgr8", "unknown")])
def test_formats_the_raw_path_refuses_are_refused_with_its_reason(fmt, words):
    with pytest.raises(ImageRejected, match=words):
        source_encoding(fmt)
    with pytest.raises(ImageRejected, match=words):
        compressed_to_rgb(encoded(cv2.cvtColor(scene(), cv2.COLOR_RGB2BGR), ".png", fmt))


def test_grey_alpha_and_16_bit_images_are_refused_after_decoding():
    grey = cv2.cvtColor(scene(), cv2.COLOR_RGB2GRAY)
    with pytest.raises(ImageRejected, match="single-channel"):
        compressed_to_rgb(encoded(grey, ".jpg"))
    with pytest.raises(ImageRejected, match="single-channel"):
        compressed_to_rgb(encoded(grey, ".png", "png"))
    bgra = cv2.cvtColor(scene(), cv2.COLOR_RGB2BGRA)
    with pytest.raises(ImageRejected, match="4-channel"):
        compressed_to_rgb(encoded(bgra, ".png", "png"))
    deep = (scene().astype(np.uint16) * 257)
    with pytest.raises(ImageRejected, match="uint16"):
        compressed_to_rgb(encoded(deep, ".png", "png"))


@pytest.mark.parametrize("ext", [".png", ".jpg"])
def test_the_pixel_limit_is_read_from_the_header_before_decoding(ext):
    msg = encoded(cv2.cvtColor(scene(), cv2.COLOR_RGB2BGR), ext)
    assert image_size(msg.data)[1:] == (80, 60)
    with pytest.raises(ImageRejected, match="larger than the limit of 4799"):
        compressed_to_rgb(msg, max_pixels=4799)
    assert compressed_to_rgb(msg, max_pixels=4800).shape == (60, 80, 3)


def test_a_png_that_claims_a_huge_size_is_refused_without_decoding():
    data = bytearray(encoded(cv2.cvtColor(scene(), cv2.COLOR_RGB2BGR), ".png").data)
    data[16:24] = (100000).to_bytes(4, "big") + (100000).to_bytes(4, "big")
    with pytest.raises(ImageRejected, match="10000000000 pixels"):
        compressed_to_rgb(SimpleNamespace(format="png", data=bytes(data)))


@pytest.mark.parametrize("data, words", [
    (b"", "no data"), (b"GIF89a....", "neither JPEG nor PNG"), (b"\xff\xd8\xff", "frame header"),
    (b"\x89PNG\r\n\x1a\n\x00", "IHDR"), ([1, 2, 300], "not a sequence of bytes")])
def test_empty_unknown_and_truncated_data_give_a_reason(data, words):
    with pytest.raises(ImageRejected, match=words):
        compressed_to_rgb(SimpleNamespace(format="jpeg", data=data))


def test_a_truncated_jpeg_body_is_refused_or_decoded_never_a_crash():
    data = encoded(cv2.cvtColor(scene(), cv2.COLOR_RGB2BGR), ".jpg").data
    for cut in range(2, len(data), 37):
        try:
            out = compressed_to_rgb(SimpleNamespace(format="jpeg", data=data[:cut]))
        except ImageRejected as err:
            assert str(err)
        else:
            assert out.shape == (60, 80, 3) and out.dtype == np.uint8


@settings(max_examples=300, deadline=None)
@given(data=st.binary(max_size=3000), fmt=st.one_of(st.sampled_from(["jpeg", "png", "rgb8; jpeg compressed bgr8"]),
                                                     st.text(max_size=30)))
def test_garbage_bytes_are_always_refused_with_a_reason(data, fmt):
    with pytest.raises(ImageRejected) as err:
        compressed_to_rgb(SimpleNamespace(format=fmt, data=data))
    assert str(err.value)


_JPEG = encoded(cv2.cvtColor(scene(), cv2.COLOR_RGB2BGR), ".jpg").data
_PNG = encoded(cv2.cvtColor(scene(), cv2.COLOR_RGB2BGR), ".png").data


@settings(max_examples=300, deadline=None)
@given(base=st.sampled_from([_JPEG, _PNG]), edits=st.lists(st.tuples(st.integers(0, 10 ** 6), st.integers(0, 255)),
                                                           min_size=1, max_size=20),
       cut=st.integers(0, 10 ** 6))
def test_corrupted_images_are_decoded_to_their_size_or_refused(base, edits, cut):
    data = bytearray(base)
    for pos, value in edits:
        data[pos % len(data)] = value
    data = bytes(data[: max(1, cut % (len(data) + 1))])
    try:
        out = compressed_to_rgb(SimpleNamespace(format="jpeg", data=data), max_pixels=10 ** 6)
    except ImageRejected as err:
        assert str(err)
        return
    assert out.ndim == 3 and out.shape[2] == 3 and out.dtype == np.uint8
    assert 0 < out.shape[0] * out.shape[1] <= 10 ** 6


def test_decoder_for_names_the_transports():
    assert decoder_for("raw") is image_to_rgb and decoder_for("compressed") is compressed_to_rgb
    with pytest.raises(ValueError, match="raw, compressed"):
        decoder_for("theora")


@pytest.mark.parametrize("kwargs", [dict(codec="gif"), dict(quality=0), dict(codec="png", png_level=10),
                                    dict(encoding="mono8")])
def test_bad_encoder_settings_raise_value_error(kwargs):
    with pytest.raises(ValueError):
        rgb_to_compressed(scene(), **kwargs)
