"""Each step of Algorithm 1 on its own, against independent implementations where one exists."""
import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy import ndimage
from skimage.filters import threshold_otsu
from skimage.measure import label, regionprops
from skimage.morphology import remove_small_objects

from fastorient import Params
from fastorient.vision import steps
from fastorient.vision.background import column_median
from fastorient.vision.axial import axial_difference, wrap_axial

D = math.radians


def ellipse_mask(shape=(240, 320), centre=(160, 120), axes=(70, 20), angle=0.0):
    m = np.zeros(shape, np.uint8)
    cv2.ellipse(m, centre, axes, -math.degrees(angle), 0, 360, 255, -1)
    return m


# ----------------------------------------------------------------- painting
def test_dark_pixel_count_counts_black_and_dark_gray_only():
    p = Params(mode="paper")
    img = np.full((10, 10, 3), 200, np.uint8)
    img[0, :] = 0                    # 10 black
    img[1, :] = (110, 100, 120)      # 10 dark gray (each channel in 95..125)
    img[2, :] = (110, 100, 130)      # not: blue channel out of range
    img[3, :] = (1, 0, 0)            # not black
    assert steps.dark_pixel_count(img, p) == 20


def test_paint_rule_paints_grays_unless_the_scene_is_dark():
    p = Params(mode="paper")
    h, w = 100, 100
    img = np.full((h, w, 3), (200, 60, 60), np.uint8)     # a red scene
    img[:10] = (20, 20, 20)                                # black strip
    img[10:20] = (150, 150, 150)                           # gray strip
    img[20:30] = (230, 230, 230)                           # white strip
    painted, dark = steps.paint_grayscale_green(img, p)
    assert not dark
    assert np.all(painted[:30] == (77, 153, 77))
    assert np.all(painted[30:] == (200, 60, 60))
    assert np.all(img[:10] == 20), "input must not be modified"
    # more than 100,000/307,200 of the frame dark gray: only white is painted
    dark_img = img.copy()
    dark_img[30:70] = (110, 110, 110)
    painted, dark = steps.paint_grayscale_green(dark_img, p)
    assert dark
    assert np.all(painted[20:30] == (77, 153, 77))
    assert np.all(painted[:20] == dark_img[:20])
    assert np.all(painted[30:70] == 110)


# ----------------------------------------------------------------- HSV and Otsu
def test_to_hsv_returns_s_and_v():
    img = np.zeros((4, 4, 3), np.uint8)
    img[0, 0] = (255, 0, 0)
    img[0, 1] = (128, 128, 128)
    s, v = steps.to_hsv(img)
    assert s.shape == v.shape == (4, 4) and s.dtype == np.uint8
    assert (s[0, 0], v[0, 0]) == (255, 255)
    assert (s[0, 1], v[0, 1]) == (0, 128)


@pytest.mark.parametrize("seed", range(4))
def test_otsu_threshold_matches_skimage(seed):
    rng = np.random.default_rng(seed)
    a = np.clip(rng.normal(60 + 20 * seed, 12, 6000), 0, 255)
    b = np.clip(rng.normal(170, 20, 3000), 0, 255)
    channel = np.concatenate([a, b]).astype(np.uint8).reshape(90, 100)
    mask, t = steps.otsu_mask(channel, "above")
    t_sk = threshold_otsu(channel)
    assert abs(t - t_sk) <= 1.0
    np.testing.assert_array_equal(mask > 0, channel > t)


def test_otsu_minority_polarity_takes_the_smaller_class():
    channel = np.full((50, 50), 200, np.uint8)
    channel[20:30, 20:30] = 50
    mask, _ = steps.otsu_mask(channel, "minority")
    assert mask[25, 25] == 255 and mask[0, 0] == 0
    mask, _ = steps.otsu_mask(channel, "above")
    assert mask[25, 25] == 0 and mask[0, 0] == 255
    with pytest.raises(ValueError):
        steps.otsu_mask(channel, "sideways")


def test_combine_is_an_intersection():
    a = np.array([[0, 255, 255]], np.uint8)
    b = np.array([[255, 0, 255]], np.uint8)
    np.testing.assert_array_equal(steps.combine(a, b), [[0, 0, 255]])


# ----------------------------------------------------------------- post-processing
def random_blobs(seed, shape=(120, 160)):
    rng = np.random.default_rng(seed)
    noise = cv2.GaussianBlur(rng.random(shape).astype(np.float32), (0, 0), 3)
    return np.where(noise > np.percentile(noise, 60), 255, 0).astype(np.uint8)


@pytest.mark.parametrize("seed", range(3))
def test_remove_small_areas_matches_skimage(seed):
    mask = random_blobs(seed)
    ours = steps.remove_small_areas(mask, 40) > 0
    ref = remove_small_objects(mask > 0, min_size=40, connectivity=2)
    np.testing.assert_array_equal(ours, ref)


@pytest.mark.parametrize("seed", range(3))
def test_fill_holes_matches_scipy(seed):
    mask = cv2.bitwise_not(random_blobs(seed))  # many enclosed holes
    np.testing.assert_array_equal(steps.fill_holes(mask) > 0, ndimage.binary_fill_holes(mask > 0))


def test_fill_holes_fills_a_ring_but_not_a_c():
    ring = np.zeros((60, 60), np.uint8)
    cv2.circle(ring, (30, 30), 20, 255, 5)
    assert steps.fill_holes(ring)[30, 30] == 255
    c_shape = ring.copy()
    c_shape[25:35, 40:60] = 0
    assert steps.fill_holes(c_shape)[30, 30] == 0


def test_open_close_removes_specks_and_bridges_gaps():
    m = ellipse_mask()
    m[5, 5] = 255                    # speck: removed by opening
    m[118:121, :] = 0                # thin cut through the ellipse: bridged by closing
    out = steps.open_close(m, 5, 7)
    assert out[5, 5] == 0
    assert out[119, 160] == 255
    np.testing.assert_array_equal(steps.open_close(m, 0, 0), m)


# ----------------------------------------------------------------- features
@pytest.mark.parametrize("angle_deg", [-89, -60, -30, 0, 15, 45, 75, 90])
def test_orientation_matches_skimage_regionprops(angle_deg):
    m = ellipse_mask(axes=(80, 22), angle=D(angle_deg))
    m[100:110, 60:70] = 255  # an asymmetric bump so it is not just the drawing angle
    _, found = steps.regions(m)
    ours = max(found, key=lambda r: r.area)
    ref = max(regionprops(label(m > 0, connectivity=2)), key=lambda r: r.area)
    # scikit-image measures from the row axis; MATLAB's Orientation = that + 90 degrees
    assert abs(axial_difference(ours.orientation, ref.orientation + math.pi / 2)) < 1e-9
    assert ours.major_axis == pytest.approx(ref.axis_major_length, rel=1e-9)
    assert ours.minor_axis == pytest.approx(ref.axis_minor_length, rel=1e-9)
    assert ours.centroid == pytest.approx(ref.centroid[::-1])
    assert ours.area == ref.area
    r0, c0, r1, c1 = ref.bbox
    assert ours.bbox == (c0, r0, c1 - c0, r1 - r0)


@pytest.mark.parametrize("angle_deg", [-80, -20, 0, 35, 89])
def test_orientation_is_counter_clockwise_on_screen(angle_deg):
    # a thin bar from (x0, y0) towards +x and up the screen (y decreasing) for a positive angle
    m = np.zeros((200, 200), np.uint8)
    a = D(angle_deg)
    p0 = (100 - 70 * math.cos(a), 100 + 70 * math.sin(a))
    p1 = (100 + 70 * math.cos(a), 100 - 70 * math.sin(a))
    cv2.line(m, tuple(int(round(v)) for v in p0), tuple(int(round(v)) for v in p1), 255, 9)
    _, found = steps.regions(m)
    assert abs(axial_difference(found[0].orientation, a)) < D(1.5)
    assert -math.pi / 2 < found[0].orientation <= math.pi / 2


def test_regions_area_filter_and_lazy_shape():
    m = ellipse_mask()
    m[0:5, 0:5] = 255
    labels, found = steps.regions(m, min_area=100, with_shape=False)
    assert len(found) == 1 and found[0].orientation is None
    steps.region_shape(labels, found[0])
    assert found[0].elongation == pytest.approx(70 / 20, rel=0.05)
    _, none = steps.regions(m, min_area=100, max_area=1000)
    assert none == []
    with pytest.raises(ValueError):
        steps.Region(1, 1, (0, 0), (0, 0, 1, 1)).elongation


def test_select_target_nearest_centre():
    rs = [steps.Region(1, 500, (20.0, 20.0), (0, 0, 1, 1)),
          steps.Region(2, 50, (170.0, 110.0), (0, 0, 1, 1)),
          steps.Region(3, 9000, (300.0, 200.0), (0, 0, 1, 1))]
    assert steps.select_target(rs, (320, 240)).label == 2
    assert steps.select_target([], (320, 240)) is None


def _region_of(mask):
    (region,) = steps.contour_regions(mask)
    return region


def test_centre_rank_puts_a_region_covering_the_centre_first():
    # a long bar from the centre to the right edge (centroid far) and a small square beside
    # the centre (centroid near): the bar covers the centre
    bar, square = np.zeros((240, 320), np.uint8), np.zeros((240, 320), np.uint8)
    cv2.rectangle(bar, (150, 110), (319, 130), 255, -1)
    cv2.rectangle(square, (120, 140), (135, 155), 255, -1)
    bar, square = _region_of(bar), _region_of(square)
    assert math.dist(square.centroid, (159.5, 119.5)) < math.dist(bar.centroid, (159.5, 119.5))
    assert steps.centre_rank(bar, (320, 240)) < steps.centre_rank(square, (320, 240))
    # neither covers it: the nearer centroid first, as select_target
    far = np.zeros((240, 320), np.uint8)
    cv2.rectangle(far, (250, 10), (300, 40), 255, -1)
    far = _region_of(far)
    assert steps.centre_rank(square, (320, 240)) < steps.centre_rank(far, (320, 240))


@pytest.mark.parametrize("obj_deg, grip_deg", [(0, 90), (30, -60), (-30, 60), (90, 0), (-89, 1),
                                               (60, -30)])
def test_gripper_angle_is_perpendicular_and_wrapped(obj_deg, grip_deg):
    g = steps.gripper_angle(D(obj_deg))
    assert g == pytest.approx(wrap_axial(D(grip_deg)))
    assert -math.pi / 2 < g <= math.pi / 2


def test_is_round_rule():
    assert steps.is_round(1.0, 1.3) and steps.is_round(1.29, 1.3)
    assert not steps.is_round(1.3, 1.3) and not steps.is_round(3.0, 1.3)


# ----------------------------------------------------------------- improved: background model
def test_background_model_ignores_shadows_and_highlights_but_not_objects():
    p = Params()
    rng = np.random.default_rng(0)
    bg = np.array([214, 192, 152], np.float32)
    img = np.clip(bg + rng.normal(0, 2, (240, 320, 3)), 0, 255).astype(np.uint8)
    img[180:220, 40:120] = (200, 40, 40)                     # a red object ...
    img[150:180, 50:130] = np.clip(bg * 0.65, 0, 255)        # ... and its cast shadow
    img[220:235, 40:120] = np.clip(bg * 1.1, 0, 255)        # ... and a reflection beside it
    img[100:140, 200:280] = (125, 125, 125)                  # a gray object
    img[40:80, 200:280] = np.clip(bg * 0.65, 0, 255)         # a dark object, table-coloured
    models = steps.background_models(img, p)
    fg = steps.foreground_mask(img, models, min_weak_area=100) > 0
    assert fg[180:220, 40:120].mean() > 0.99
    assert fg[152:178, 52:128].mean() < 0.01, "a shadow touching its caster is background"
    assert fg[222:235, 42:118].mean() < 0.01
    assert fg[100:140, 200:280].mean() > 0.99
    # the same darkening standing alone cannot be a cast shadow: it is an object
    assert fg[42:78, 202:278].mean() > 0.99
    assert fg[:30].mean() < 0.01
    # without the ambiguous-region step every shadow-like region is background
    plain = steps.foreground_mask(img, models, min_weak_area=10 ** 9) > 0
    assert plain[42:78, 202:278].mean() < 0.01


def test_background_model_fits_two_surfaces():
    p = Params()
    img = np.zeros((240, 320, 3), np.uint8)
    img[:, :160] = (150, 105, 68)   # wood
    img[:, 160:] = (0, 0, 0)        # black mat
    img[100:140, 120:200] = (60, 60, 62)  # a dark gray object across both
    models = steps.background_models(img, p)
    assert len(models) >= 2
    fg = steps.foreground_mask(img, models) > 0
    assert fg[100:140, 120:200].mean() > 0.99
    assert fg[:90].mean() < 0.01 and fg[150:].mean() < 0.01


@settings(max_examples=80, deadline=None)
@given(st.integers(1, 400), st.integers(1, 3), st.sampled_from([np.float32, np.float64]),
       st.integers(0, 2 ** 31 - 1))
def test_column_median_is_numpys_median(n, c, dtype, seed):
    """background.column_median (the k-means start and the split's chromaticity) gives
    np.median(axis=0) exactly, for odd and even counts, ties and repeated values included."""
    rng = np.random.default_rng(seed)
    a = rng.integers(0, 6, (n, c)).astype(dtype) * rng.choice([1.0, 0.37])
    assert np.array_equal(column_median(a), np.median(a, axis=0))
