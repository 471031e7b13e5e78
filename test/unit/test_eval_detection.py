"""Detection and orientation classes from masks (fastorient.eval.detection), on drawn masks."""
import math

import cv2
import numpy as np
import pytest

from fastorient.eval import detection as d

H, W = 240, 320


def ellipse(cx=160, cy=120, a=60, b=20, angle_deg=30.0):
    m = np.zeros((H, W), np.uint8)
    cv2.ellipse(m, (cx, cy), (a, b), -angle_deg, 0, 360, 1, -1)   # cv2 angles are clockwise on screen
    return m.astype(bool)


def score(true, det, shadow=None, gray=None):
    shadow = np.zeros_like(true) if shadow is None else shadow
    missing = d.missing_pixels(true, det)
    gray_missing = missing & gray if gray is not None else np.zeros_like(true)
    return d.score_frame(true, det, shadow, gray_missing)


def test_an_exact_or_slightly_eroded_outline_is_complete():
    t = ellipse()
    assert score(t, t).category == "complete"
    eroded = cv2.erode(t.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    s = score(t, eroded)
    assert s.category == "complete" and s.iou < 1.0


def test_nothing_found_is_none_and_a_background_pick_is_incorrect():
    t = ellipse()
    assert score(t, None).category == "none"
    assert score(t, np.zeros_like(t)).category == "none"
    whole = np.ones_like(t)
    s = score(t, whole)
    assert s.category == "incorrect" and s.precision < d.MIN_PRECISION
    other = ellipse(cx=60, cy=50, a=30, b=15)
    assert score(t, other).category == "incorrect"


def test_added_shadow_pixels_make_a_shadow_partial():
    t = ellipse()
    shadow = np.roll(ellipse(), 25, axis=0) & ~t
    s = score(t, t | shadow, shadow=shadow)
    assert s.category == "shadows" and s.extra_shadow > d.PARTIAL_FRACTION
    # The same extra pixels outside any shadow: background
    assert score(t, t | shadow).category == "background"
    # ...and the shadow pixels do not count against the target's precision
    assert s.precision > 0.99


def test_missing_pixels_are_gray_parts_or_illumination():
    t = ellipse()
    half = t.copy()
    half[:, 160:] = False
    gray = np.zeros_like(t)
    gray[:, 160:] = True
    assert score(t, half, gray=gray & t).category == "gray_parts"
    assert score(t, half).category == "illumination"


def test_a_few_missing_pixels_stay_complete_and_the_tolerance_is_in_pixels():
    t = ellipse()
    det = t.copy()
    det[118:122, 100:108] = False          # a small hole: 32 px, well under 5% of the area
    assert score(t, det).category == "complete"
    shifted = np.roll(t, d.TOLERANCE_PX, axis=1)   # within the tolerance everywhere
    assert score(t, shifted).category == "complete"
    far = np.roll(t, 6 * d.TOLERANCE_PX, axis=1)
    assert score(t, far).category != "complete"


def test_trial_category_is_the_most_frequent_and_ties_go_to_the_worse():
    assert d.trial_category(["complete"] * 8 + ["shadows"] * 7) == "complete"
    assert d.trial_category(["complete"] * 5 + ["gray_parts"] * 5) == "gray_parts"
    assert d.trial_category(["incorrect", "complete"]) == "incorrect"
    assert d.trial_category([]) == "none"


@pytest.mark.parametrize("angle", [-80.0, -30.0, 0.0, 45.0, 89.0])
def test_mask_axis_gives_the_regionprops_angle_and_elongation(angle):
    a, e = d.mask_axis(ellipse(a=70, b=20, angle_deg=angle))
    assert abs(math.degrees(a) - angle) < 1.5 or abs(abs(math.degrees(a) - angle) - 180) < 1.5
    assert e == pytest.approx(3.5, rel=0.1)
    _, e_round = d.mask_axis(ellipse(a=40, b=39))
    assert e_round < d.ROUND_ELONGATION


def test_orientation_classes_as_the_paper_plus_wrong_target_and_round():
    assert d.orientation_category(None, False, False, False) == "none"
    assert d.orientation_category(2.0, True, False, False) == "aligned"
    assert d.orientation_category(12.0, True, False, False) == "affected"
    assert d.orientation_category(25.0, True, False, False) == "incorrect"
    assert d.orientation_category(2.0, True, True, False) == "incorrect"     # not the object
    assert d.orientation_category(40.0, True, False, True) == "round"
