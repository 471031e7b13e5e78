"""The malformed and adversarial sensor_msgs/Image messages of ``bench/fuzz_node.py`` (issue 13).

:func:`make_case` draws one case from a seeded generator: ``(family, msg, expect)`` where
``expect`` is

- ``"garbage"``: the node must answer (orientation, same header) with found=false;
- ``"dropped"``: a stamp too old or too far in the future: no answer, counted in ~statistics;
- ``"control"``: a real synthetic scene, expected to be found (shows the node still works);
- ``"smooth"``: a smooth synthetic pattern (gradients): not noise, not an object either; its
  found rate is reported separately and does not count as garbage (a soft blob in the middle of
  a radial gradient is, to FastOrient, a blob).

Families: noise of every kind and size (fastorient.vision.noise_frames, 32x32 up to 1280x960,
rgb8/bgr8, padded rows), wrong or unknown encodings, float images full of NaN, zero and tiny
and huge dimensions, a step shorter than a row or inconsistent with the data, truncated and
over-long data, constant frames, pixel-scale checkerboards and stripes, stale and future stamps
(and zero stamps, and stamps just inside ~max_future).
"""
import math

import cv2
import numpy as np
from sensor_msgs.msg import Image

from fastorient.vision.noise_frames import NOISE_KINDS, noise_frame
from fastorient.vision.synthetic import random_scene

ENCODINGS = ["mono8", "mono16", "rgba8", "bgra8", "rgb16", "bgr16", "8UC1", "8UC3", "8UC4", "16UC3",
             "32FC1", "32FC3", "64FC1", "bayer_rggb8", "bayer_bggr16", "yuv422", "RGB8", "rgb8 ",
             "", "jpeg", "\x00rgb8", "rgb8" * 20]
#: family -> weight (out of 100)
FAMILIES = {"noise": 36, "encoding": 9, "float nan": 4, "size": 9, "step": 8, "data length": 8,
            "constant": 5, "pixel pattern": 5, "stamp": 9, "control": 3, "smooth": 2, "padded noise": 2}


def image(rgb, encoding="rgb8", pad=0):
    """A valid Image of HxWx3 RGB pixels (``pad`` bytes after each row)."""
    h, w = rgb.shape[:2]
    pixels = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR) if encoding == "bgr8" else rgb
    rows = np.zeros((h, w * 3 + pad), np.uint8)
    rows[:, :w * 3] = pixels.reshape(h, -1)
    return Image(height=h, width=w, encoding=encoding, is_bigendian=0, step=w * 3 + pad, data=rows.tobytes())


def _size(rng, big=0.05):
    if rng.random() < big:
        return int(rng.integers(480, 961)), int(rng.integers(640, 1281))
    return int(rng.integers(32, 481)), int(rng.integers(32, 641))


def _noise(rng, shape=None):
    return noise_frame(NOISE_KINDS[int(rng.integers(len(NOISE_KINDS)))], shape or _size(rng),
                       int(rng.integers(2 ** 32)))


def _pattern(rng, h, w):
    yy, xx = np.mgrid[0:h, 0:w]
    p = int(rng.integers(1, 3))
    if rng.random() < 0.5:
        m = (xx // p + yy // p) % 2
    else:
        m = (xx // p) % 2 if rng.random() < 0.5 else (yy // p) % 2
    a, b = rng.integers(0, 256, 3), rng.integers(0, 256, 3)
    return (a * m[..., None] + b * (1 - m[..., None])).astype(np.uint8)


def _smooth(rng, h, w):
    a, b = rng.uniform(0, 255, 3), rng.uniform(0, 255, 3)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    if rng.random() < 0.5:
        th = rng.uniform(0, math.pi)
        t = xx * math.cos(th) + yy * math.sin(th)
    else:
        t = np.hypot(xx - w / 2, yy - h / 2)
    t = (t - t.min()) / max(1e-6, float(np.ptp(t)))
    return (a + (b - a) * t[..., None]).astype(np.uint8)


def make_case(rng, controls):
    """One case: ``(family, sensor_msgs/Image, expect, stamp_offset)``; the caller stamps the
    message with now + stamp_offset (None: a zero stamp)."""
    families = list(FAMILIES)
    weights = np.array([FAMILIES[f] for f in families], float)
    family = families[int(rng.choice(len(families), p=weights / weights.sum()))]
    offset, expect = 0.0, "garbage"
    if family == "noise":
        msg = image(_noise(rng), "rgb8" if rng.random() < 0.7 else "bgr8")
    elif family == "padded noise":
        msg = image(_noise(rng), "rgb8", pad=int(rng.integers(1, 64)))
    elif family == "encoding":
        h, w = _size(rng, 0)
        channels = int(rng.integers(1, 5))
        depth = int(rng.choice([1, 2, 4]))
        msg = Image(height=h, width=w, encoding=ENCODINGS[int(rng.integers(len(ENCODINGS)))],
                    step=w * channels * depth, data=rng.integers(0, 256, h * w * channels * depth, dtype=np.uint8).tobytes())
    elif family == "float nan":
        h, w = _size(rng, 0)
        c = int(rng.choice([1, 3]))
        values = rng.choice(np.array([np.nan, np.inf, -np.inf, 1e38], np.float32), (h, w, c))
        msg = Image(height=h, width=w, encoding=f"32FC{c}", step=w * c * 4, data=values.tobytes())
    elif family == "size":
        which = rng.integers(0, 4)
        if which == 0:  # zero width or height, any data
            h, w = (0, int(rng.integers(0, 640))) if rng.random() < 0.5 else (int(rng.integers(0, 480)), 0)
            msg = Image(height=h, width=w, encoding="rgb8", step=w * 3, data=bytes(int(rng.integers(0, 100))))
        elif which == 1:  # below FastOrient's minimum, well-formed
            h, w = int(rng.integers(1, 32)), int(rng.integers(1, 641))
            if rng.random() < 0.5:
                h, w = w, h
            msg = image(_noise(rng, (min(h, 480), min(w, 640))))
        elif which == 2:  # huge header, little data
            h, w = int(rng.integers(5000, 2 ** 31)), int(rng.integers(5000, 2 ** 31))
            msg = Image(height=h, width=w, encoding="rgb8", step=min(2 ** 32 - 1, w * 3), data=bytes(1000))
        else:  # huge and consistent: rejected by ~max_pixels before it is read
            msg = Image(height=2161, width=3841, encoding="bgr8", step=3841 * 3, data=bytes(2161 * 3841 * 3))
    elif family == "step":
        msg = image(_noise(rng, _size(rng, 0)))
        msg.step = int(rng.choice([0, 1, msg.width * 3 - 1, msg.width * 3 + 1, int(rng.integers(0, 2 ** 32))]))
    elif family == "data length":
        msg = image(_noise(rng, _size(rng, 0)))
        n = len(msg.data)
        cut = int(rng.integers(1, max(2, n)))
        msg.data = msg.data[:n - cut] if rng.random() < 0.6 else msg.data + bytes(int(rng.integers(1, 5000)))
    elif family == "constant":
        h, w = _size(rng)
        msg = image(np.full((h, w, 3), rng.integers(0, 256, 3), np.uint8))
    elif family == "pixel pattern":
        msg = image(_pattern(rng, *_size(rng, 0)))
    elif family == "stamp":
        msg = image(controls[int(rng.integers(len(controls)))] if rng.random() < 0.5 else _noise(rng, (120, 160)))
        which = rng.integers(0, 10)
        if which < 4:
            offset, expect = -float(rng.choice([1.0, 10.0, 1000.0, 1e6])), "dropped"   # stale
        elif which < 8:
            offset, expect = float(rng.choice([0.2, 1.0, 10.0, 1000.0, 1e6])), "dropped"  # future
        elif which == 8:
            offset = 0.05  # within ~max_future: processed
        else:
            offset = None  # zero stamp: processed (warned once)
        if expect != "dropped" and msg.width == 640:
            expect = "control"
    elif family == "control":
        msg, expect = image(controls[int(rng.integers(len(controls)))], "rgb8" if rng.random() < 0.5 else "bgr8"), "control"
    else:  # smooth
        msg, expect = image(_smooth(rng, *_size(rng, 0))), "smooth"
    return family, msg, expect, offset


def warmup_cases():
    """The largest messages of the stream, sent once before it (not counted)."""
    return [Image(height=2161, width=3841, encoding="bgr8", step=3841 * 3, data=bytes(2161 * 3841 * 3)),
            image(noise_frame("uniform", (960, 1280), 0)), image(noise_frame("gauss", (960, 1280), 1), "bgr8")]


def control_frames(n=8):
    """Real synthetic 640x480 scenes (an object near the centre)."""
    return [random_scene(3000 + i, shape=(480, 640)).rgb for i in range(n)]
