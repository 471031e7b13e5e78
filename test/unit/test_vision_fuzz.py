"""Property-based fuzzing of FastOrient.detect / estimate (hypothesis; issue 13).

- frames below the minimum size are refused with a ValueError saying so, at any shape;
- noise (fastorient.vision.noise_frames: pixel-independent values of many distributions --
  uniform bytes, a sub-range, binary, Gaussian, grey, one channel, salt and pepper, float bit
  patterns such as NaN) is never found, at any frame size from 32x32 to 640x480, in either mode;
- on any content (hypothesis draws the bytes) detect returns a consistent Detection;
- combine() of the detections equals estimate() of the frames, masks dropped or not.
"""
import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays

from fastorient import Detection, FastOrient, Params
from fastorient.vision import evidence
from fastorient.vision.noise_frames import NOISE_KINDS, noise_frame
from fastorient.vision.synthetic import random_scene

MODES = {"improved": FastOrient(), "paper": FastOrient(Params(mode="paper"))}


def noise(kind, shape, seed):
    return noise_frame(kind, shape, seed)


sides = st.integers(evidence.MIN_FRAME_SIDE, 160)


@settings(max_examples=250, deadline=None)
@given(kind=st.sampled_from(NOISE_KINDS), h=sides, w=sides, seed=st.integers(0, 2 ** 32 - 1),
       mode=st.sampled_from(sorted(MODES)))
def test_noise_is_never_found(kind, h, w, seed, mode):
    det = MODES[mode].detect(noise(kind, (h, w), seed))
    assert not det.found, f"{kind} noise {w}x{h} (seed {seed}) found in {mode} mode: area {det.area}"


@settings(max_examples=20, deadline=None)
@given(kind=st.sampled_from(NOISE_KINDS), h=st.integers(160, 480), w=st.integers(160, 640),
       seed=st.integers(0, 2 ** 32 - 1), mode=st.sampled_from(sorted(MODES)))
def test_noise_is_never_found_in_large_frames(kind, h, w, seed, mode):
    assert not MODES[mode].detect(noise(kind, (h, w), seed)).found


def test_the_issue_reproduction_is_refused():
    frame = np.random.default_rng(0).integers(0, 256, (4, 61, 3), dtype=np.uint8)
    with pytest.raises(ValueError, match="61x4 pixels is too small"):
        FastOrient().detect(frame)


@settings(max_examples=100, deadline=None)
@given(h=st.integers(1, 300), w=st.integers(1, 300), mode=st.sampled_from(sorted(MODES)))
def test_small_frames_are_refused_and_large_enough_ones_are_not(h, w, mode):
    frame = np.zeros((h, w, 3), np.uint8)
    if min(h, w) < evidence.MIN_FRAME_SIDE:
        with pytest.raises(ValueError, match=f"{w}x{h} pixels is too small"):
            MODES[mode].detect(frame)
    else:
        assert isinstance(MODES[mode].detect(frame), Detection)


@settings(max_examples=100, deadline=None)
@given(frame=arrays(np.uint8, st.tuples(st.integers(32, 64), st.integers(32, 64), st.just(3))),
       mode=st.sampled_from(sorted(MODES)))
def test_any_content_gives_a_consistent_detection(frame, mode):
    det = MODES[mode].detect(frame)
    assert det.mask.shape == frame.shape[:2] and det.mask.dtype == bool
    if not det.found:
        assert det.area == 0 and not det.mask.any() and math.isnan(det.object_angle)
        return
    assert det.area == int(det.mask.sum()) > 0
    assert -math.pi / 2 < det.object_angle <= math.pi / 2 and -math.pi / 2 < det.gripper_angle <= math.pi / 2
    x, y, w, h = det.bbox
    assert 0 <= x and 0 <= y and x + w <= frame.shape[1] and y + h <= frame.shape[0]


@pytest.mark.parametrize("mode", sorted(MODES))
def test_combine_of_detections_is_estimate_of_frames(mode):
    fo = MODES[mode]
    frames = [random_scene(40 + i, background="beige", kind="pen").rgb for i in range(4)]
    frames.append(noise("uniform", (120, 160), 1))
    est = fo.estimate(frames)
    slim = fo.combine(dataclasses.replace(fo.detect(f), mask=None) for f in frames)
    assert est.found and slim.found and slim.n_found == est.n_found >= 2 and slim.n_frames == 5
    assert slim.object_angle == est.object_angle and slim.spread == est.spread
    assert all(d.mask is None for d in slim.detections)
    assert not fo.combine([]).found
    with pytest.raises(ValueError, match="Detection"):
        fo.combine([frames[0]])


def test_noise_frames_are_what_they_say():
    for kind in NOISE_KINDS:
        a, b = noise_frame(kind, (40, 50), 3), noise_frame(kind, (40, 50), 3)
        assert a.shape == (40, 50, 3) and a.dtype == np.uint8 and np.array_equal(a, b)
    assert set(np.unique(noise_frame("binary", (40, 50), 1))) == {0, 255}
    grey = noise_frame("grey", (40, 50), 1)
    assert np.array_equal(grey[..., 0], grey[..., 2])
    with pytest.raises(ValueError, match="unknown noise kind"):
        noise_frame("pink", (40, 50), 0)
    with pytest.raises(ValueError, match="positive"):
        noise_frame("uniform", (0, 50), 0)
