"""Improved mode's completion of a target by its outline (issue 14: partial detections).

A tube whose body is the board's own gray and whose cap is dark: the colour cue finds the cap
only, and its axis is the cap's; the body's outline is a sharp step all the same, and the
completed target is the whole tube. A cast shadow, closed in one outline with its caster, is
not added; nor is an outline larger than the largest target.
"""
import math

import cv2
import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

from fastorient import FastOrient, Params
from fastorient.vision import background, foreground, outline, steps, target
from fastorient.vision.axial import axial_difference
from fastorient.vision.synthetic import ObjectSpec, make_background, mask_orientation, render

IMPROVED = FastOrient()
#: The colour cues and their completions alone (the learned cue's second opinion left out).
COLOUR_CUES = FastOrient(Params(learned_cue=False))


def _rect(u0, u1, v0, v1):
    return np.array([[u0, v0], [u1, v0], [u1, v1], [u0, v1]], float)


def _board(level):
    return np.full((480, 640, 3), float(level), np.float32)


def _tube(seed, body_delta):
    """A 300x50 px tube at a random angle: a dark 70 px cap at one end and a body
    ``body_delta`` gray levels off the 150 board (inside its texture band)."""
    rng = np.random.default_rng(seed)
    angle = rng.uniform(-1.5, 1.5)
    body = (150 + body_delta,) * 3
    spec = ObjectSpec("tube", (320, 240), angle, [
        (_rect(-150, 150, -25, 25), body),
        (_rect(-150, -80, -27, 27), (45, 45, 50))])
    rgb, masks = render([spec], _board(150), rng, noise=2.0)
    return rgb, masks[0]


def _error_deg(det, truth):
    return abs(math.degrees(axial_difference(det.object_angle, truth)))


def _iou(a, b):
    return (a & b).sum() / max(1, (a | b).sum())


def test_a_tube_in_the_boards_gray_is_found_whole_from_its_cap(monkeypatch):
    """Six tubes with a body 11 gray levels under the board: the colour cue finds the cap (or
    the cap and a part of the body), the completion the whole tube in at least five; it never
    makes a target worse. (Seed 1's body outline is not closed: its target stays the cap.)"""
    whole = 0
    for seed in range(6):
        rgb, mask = _tube(seed, -11)
        truth, _ = mask_orientation(mask)
        det = COLOUR_CUES.detect(rgb)
        with monkeypatch.context() as m:
            m.setattr(target, "complete_by_outline", lambda work, region, *a, **k: region)
            m.setattr(target, "flood", lambda work, region, *a, **k: region)
            colour_only = COLOUR_CUES.detect(rgb)
        assert det.found and colour_only.found
        assert _iou(colour_only.mask, mask) < 0.7
        assert _iou(det.mask, mask) >= _iou(colour_only.mask, mask) - 0.01
        if _iou(det.mask, mask) >= 0.85:
            assert _error_deg(det, truth) <= 3
            whole += 1
    assert whole >= 5


def test_completion_keeps_a_target_with_no_outline_round_it():
    """On a board with no edges but the target's own, the target comes back as it was."""
    rng = np.random.default_rng(1)
    spec = ObjectSpec("bar", (320, 240), 0.3, [(_rect(-100, 100, -20, 20), (200, 40, 40))])
    rgb, _ = render([spec], _board(150), rng, noise=2.0)
    work, _ = IMPROVED._working_image(rgb)
    regions = steps.contour_regions(cv2.inRange(work, (120, 0, 0), (255, 100, 100)), 10)
    target = max(regions, key=lambda r: r.area)
    out = outline.complete_by_outline(work, target, 0.05, 3, 0.5 * work.shape[0] * work.shape[1])
    # its own outline encloses it, no more than it: the same region
    assert out is target


def test_completion_never_takes_an_outline_larger_than_the_largest_target():
    rgb, mask = _tube(0, -11)
    work, scale = IMPROVED._working_image(rgb)
    models = steps.background_models(work, IMPROVED.params)
    colour = IMPROVED._colour_mask(work, models, scale)
    cap = max(steps.contour_regions(colour, 20), key=lambda r: r.area)
    assert cap.area < 0.5 * mask.sum() * scale ** 2
    assert outline.complete_by_outline(work, cap, 0.05, 3, 1.5 * cap.area, models) is cap
    grown = outline.complete_by_outline(work, cap, 0.05, 3, work.shape[0] * work.shape[1], models)
    assert grown.area > 2 * cap.area


def test_a_soft_cast_shadow_closed_with_its_caster_is_not_added():
    """A bar with a long soft shadow on beige: its outline and the shadow's are one, and what
    the outline adds is table in shade."""
    rng = np.random.default_rng(11)
    spec = ObjectSpec("bar", (320, 240), -0.5, [(_rect(-130, 130, -18, 18), (200, 60, 140))],
                      shadow=0.45, shadow_offset=(12.0, 9.0))
    rgb, masks = render([spec], make_background("beige", rng), rng, noise=2.0)
    det = IMPROVED.detect(rgb)
    assert det.found
    assert (det.mask & ~masks[0]).sum() < 0.15 * masks[0].sum()
    assert _iou(det.mask, masks[0]) > 0.8


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 255), min_size=1, max_size=60), st.integers(0, 10000),
       st.floats(0.0, 100.0))
def test_the_edge_threshold_percentile_is_numpys(pattern, n, q):
    # both ways of finding it: a partition up to _PARTITION_MAX values, a histogram beyond
    v = np.resize(np.array(pattern, np.uint8), n)
    expected = float(np.percentile(v, q)) if v.size else 0.0
    assert foreground._percentile(v, q) == pytest.approx(expected, abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.integers(5, 60), st.integers(5, 60), st.integers(1, 4), st.integers(0, 1))
def test_the_band_index_holds_each_border_pixel_once(h, w, b, edge):
    # the border band (the background samples', edge 0; the edge threshold's, edge 1): every
    # pixel less than b from the image's edge and at least `edge` from it, once
    b = max(b, edge + 1)
    assume(2 * b <= min(h, w))  # the band's domain (the strips would overlap)
    index = background.band_index(h, w, b, edge)
    rows, cols = np.divmod(np.arange(h * w), w)
    depth = np.minimum(np.minimum(rows, h - 1 - rows), np.minimum(cols, w - 1 - cols))
    expected = np.flatnonzero((depth >= edge) & (depth < b))
    assert index.size == np.unique(index).size
    assert np.array_equal(np.sort(index), expected)
