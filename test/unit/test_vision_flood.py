"""Improved mode's completion of a partly found target by a watershed (issue 14: partial
detections of smoothly shaded objects in the table's own colour).

A white bar on a white board, lit from above: its flanks are the board's white and the colour cue
finds the bright ridge along its middle; the flood takes the whole bar. On a board with no
step around the target's weak ends the floods meet on the noise, and what they would add is
not taken. A target whose outline is an edge all round is not flooded, and what
:func:`~fastorient.vision.parts.split_touching` cut off it is not taken back.
"""
import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from fastorient import FastOrient, Params
from fastorient.vision import flood, foreground, steps, target
from fastorient.vision.axial import axial_difference

# the colour cues and their completions: the learned cue's second opinion (test_vision_pixels)
# also finds these bars whole, with or without the flood
IMPROVED = FastOrient(Params(learned_cue=False))
H, W = 480, 640


def white_bar(seed, board=235.0, rim=215.0, peak=252.0, length=300, width=80):
    """A shaded bar (cylinder lying on the board, seen from above), its mask and its angle."""
    rng = np.random.default_rng(seed)
    angle = rng.uniform(-1.5, 1.5)
    cx, cy = 320 + rng.uniform(-20, 20), 240 + rng.uniform(-20, 20)
    yy, xx = np.mgrid[0:H, 0:W].astype(np.float32)
    u = (xx - cx) * math.cos(angle) - (yy - cy) * math.sin(angle)
    v = (xx - cx) * math.sin(angle) + (yy - cy) * math.cos(angle)
    inside = (np.abs(u) <= length / 2) & (np.abs(v) <= width / 2)
    ridge = np.sqrt(np.clip(1 - (2 * v / width) ** 2, 0, 1))
    img = np.full((H, W), board, np.float32)
    img[inside] = (rim + (peak - rim) * ridge)[inside]
    img += rng.normal(0, 1.5, img.shape)
    rgb = np.clip(img[..., None] * np.array([1.0, 0.99, 0.97]), 0, 255).astype(np.uint8)
    return rgb, inside, angle


def _iou(det, mask):
    return (det.mask & mask).sum() / (det.mask | mask).sum() if det.found else 0.0


def _without_flood(monkeypatch, rgb):
    with monkeypatch.context() as m:
        m.setattr(target, "flood", lambda work, region, *a, **k: region)
        return IMPROVED.detect(rgb)


@pytest.mark.parametrize("seed", [3, 4])
def test_a_white_bar_found_by_its_ridge_is_flooded_whole(monkeypatch, seed):
    rgb, mask, angle = white_bar(seed)
    ridge_only = _without_flood(monkeypatch, rgb)
    det = IMPROVED.detect(rgb)
    assert ridge_only.found and _iou(ridge_only, mask) < 0.6
    assert _iou(det, mask) >= 0.75
    assert abs(math.degrees(axial_difference(det.object_angle, angle))) <= 3


def test_floods_meeting_on_noise_add_nothing(monkeypatch):
    # The bar's ends are 10-25 gray levels off the board: no step all round, and the floods
    # meet somewhere on the board's noise beyond them.
    rgb, mask, _ = white_bar(1, board=225.0, rim=190.0, peak=250.0)
    det = IMPROVED.detect(rgb)
    assert _iou(det, mask) >= 0.9
    with monkeypatch.context() as m:
        m.setattr(flood, "NEW_OUTLINE_OVER_TABLE", 0.0)
        leaked = IMPROVED.detect(rgb)
    assert _iou(leaked, mask) < 0.6


def checker_tiles(seed):
    """A bar of a random colour on two-tone tiles with dark grout (as bench/holdout_check.py's
    tiles), its mask."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:H, 0:W].astype(np.float32)
    size = rng.uniform(50, 90)
    a, b = rng.uniform(120, 230, 3), rng.uniform(120, 230, 3)
    th = rng.uniform(0, math.pi / 2)
    u = (xx * math.cos(th) + yy * math.sin(th)) / size
    v = (-xx * math.sin(th) + yy * math.cos(th)) / size
    checker = ((np.floor(u) + np.floor(v)) % 2)[..., None]
    img = a * checker + b * (1 - checker)
    grout = ((np.abs(u - np.round(u)) < 0.03) | (np.abs(v - np.round(v)) < 0.03))[..., None]
    img = np.where(grout, np.full(3, 90.0), img)
    mask = np.zeros((H, W), np.uint8)
    corners = cv2.boxPoints(((320 + rng.uniform(-25, 25), 240 + rng.uniform(-25, 25)), (200, 45),
                             math.degrees(rng.uniform(-1.5, 1.5))))
    cv2.fillPoly(mask, [np.round(corners).astype(np.int32)], 255)
    img[mask > 0] = rng.uniform(40, 220, 3)
    img += rng.normal(0, 2.5, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8), mask > 0


def test_the_flood_does_not_follow_the_grout_of_tiles(monkeypatch):
    # The bar's outline is weaker than the grout (the edge cue's threshold is set by it), so it
    # is flooded; the grout is a step, but no more of one than the border band's own.
    def whole(n_seeds=10):
        return sum(_iou(IMPROVED.detect(rgb), mask) >= 0.8
                   for rgb, mask in map(checker_tiles, range(n_seeds)))
    assert whole() >= 9
    with monkeypatch.context() as m:
        m.setattr(flood, "TABLE_PERCENTILE", 50.0)   # the border's median: the flat tiles
        assert whole() <= 5


def _regions(mask):
    (region,) = steps.contour_regions(mask)
    return region


def _bar_scene():
    """A 200-level bar on a 100 board (working scale), and its left third as a region."""
    rng = np.random.default_rng(0)
    img = np.full((160, 213, 3), 100, np.uint8)
    cv2.rectangle(img, (50, 60), (160, 100), (200, 200, 200), -1)
    img = np.clip(img + rng.normal(0, 1.0, img.shape), 0, 255).astype(np.uint8)
    left = np.zeros((160, 213), np.uint8)
    cv2.rectangle(left, (50, 60), (85, 100), 255, -1)
    right = np.zeros((160, 213), np.uint8)
    cv2.rectangle(right, (86, 60), (160, 100), 255, -1)
    return img, _regions(left), _regions(right), _regions(cv2.bitwise_or(left, right))


def test_a_region_cut_inside_an_object_is_flooded_to_its_outline():
    img, left, _, whole = _bar_scene()
    grown = flood.complete_by_flood(img, left, 0.05, 0.5 * img.shape[0] * img.shape[1])
    assert grown is not left
    assert abs(grown.area - whole.area) <= 0.05 * whole.area


def test_what_was_cut_off_the_target_is_not_taken_back():
    img, left, right, whole = _bar_scene()
    max_area = 0.5 * img.shape[0] * img.shape[1]
    assert flood.complete_by_flood(img, left, 0.05, max_area, others=[right]) is left
    assert flood.complete_by_flood(img, left, 0.05, max_area, others=[whole]) is left


def test_a_target_with_an_edge_all_round_is_left_alone():
    img, _, _, whole = _bar_scene()
    assert flood.complete_by_flood(img, whole, 0.05, 1e9) is whole


def test_a_flood_larger_than_max_area_is_not_taken():
    img, left, _, whole = _bar_scene()
    assert flood.complete_by_flood(img, left, 0.05, 0.9 * whole.area) is left


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), x=st.integers(10, 150), y=st.integers(10, 100),
       w=st.integers(4, 50), h=st.integers(4, 50), max_fraction=st.floats(0.05, 1.0))
def test_any_image_gives_the_target_or_a_larger_region_within_max_area(seed, x, y, w, h, max_fraction):
    rng = np.random.default_rng(seed)
    img = rng.integers(0, 256, (160, 213, 3), dtype=np.uint8)
    if seed % 2:
        img = cv2.GaussianBlur(img, (0, 0), 3)
    box = np.zeros((160, 213), np.uint8)
    cv2.rectangle(box, (x, y), (x + w, y + h), 255, -1)
    region = _regions(box)
    max_area = max_fraction * 160 * 213
    out = flood.complete_by_flood(img, region, 0.05, max_area)
    assert out is region or (flood.MIN_GROWTH * region.area <= out.area <= max_area)


def hue_step_on_wood(seed):
    """Working scale: a pink bar on wavy brown wood of the bar's gray level, and the bar's
    region."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:160, 0:213].astype(np.float32)
    waves = np.sin(xx / 9.0 + 3.0 * np.sin(yy / 23.0 + rng.uniform(0, 6)))[..., None]
    img = np.array([160.0, 110.0, 70.0]) * (1.0 + 0.3 * waves)
    mask = np.zeros((160, 213), np.uint8)
    corners = cv2.boxPoints(((106 + rng.uniform(-10, 10), 80 + rng.uniform(-10, 10)), (80, 28),
                             math.degrees(rng.uniform(-1.5, 1.5))))
    cv2.fillPoly(mask, [np.round(corners).astype(np.int32)], 255)
    img[mask > 0] = (200.0, 88.0, 130.0)   # gray level 127, the wood's mean 120
    img += rng.normal(0, 1.5, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8), _regions(mask)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_hue_step_of_the_tables_brightness_is_an_edge(monkeypatch, seed):
    img, bar = hue_step_on_wood(seed)
    inside = steps.contour_roi(bar)
    # the premise: in the gray level the bar's outline is weaker than the wood's grain
    assert flood.edge_share(*flood.edge_gradient(img, 0.05), inside, bar.bbox) < flood.MIN_EDGE_SHARE
    calls = []
    monkeypatch.setattr(flood.cv2, "watershed", lambda *a: calls.append(a))
    assert flood.complete_by_flood(img, bar, 0.05, 0.5 * 160 * 213) is bar
    assert not calls


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), smooth=st.booleans())
def test_a_gray_image_has_no_chroma_edge(seed, smooth):
    rng = np.random.default_rng(seed)
    gray = rng.integers(0, 256, (60, 80), dtype=np.uint8)
    if smooth:
        gray = cv2.GaussianBlur(gray, (0, 0), 2)
    grad, threshold = flood.chroma_gradient(np.dstack([gray] * 3), 0.05)
    assert grad.shape == gray.shape and not grad.any()
    assert threshold == foreground.EDGE_MIN


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), h=st.integers(8, 70), w=st.integers(8, 90))
def test_the_chroma_gradient_is_that_of_the_two_opponent_channels(seed, h, w):
    """chroma_gradient, whose transform has a third channel of zeros for speed, gives the larger
    3x3 morphological gradient of R - G + 128 and B - G + 128 (saturated), each channel alone."""
    rgb = np.random.default_rng(seed).integers(0, 256, (h, w, 3), dtype=np.uint8)
    r, g, b = (c.astype(np.int16) for c in cv2.split(cv2.blur(rgb, (3, 3))))
    kernel = np.ones((3, 3), np.uint8)
    expected = np.maximum(*(cv2.morphologyEx(np.clip(c - g + 128, 0, 255).astype(np.uint8),
                                             cv2.MORPH_GRADIENT, kernel) for c in (r, b)))
    assert np.array_equal(foreground.chroma_gradient(rgb, 0.05)[0], expected)
