"""Repetitions that really differ, and the reach of the hand-held camera (variation, setups)."""
import math

import numpy as np
import pytest

from fastorient.sim.objects import OBJECT_NAMES, OBJECTS
from fastorient.sim.setups import (END_DISTANCE, SETUPS, START_DISTANCE, UPRIGHT, approach_for,
                                   get_setup, hand_path, nominal_yaw, reach_line, stable_seed)
from fastorient.sim.variation import apply_light_and_sensor, draw_variation, min_jerk

CENTRE = np.array([0.78, 0.0, 0.76])
TABLE_Z = 0.74


def test_the_paper_has_26_objects_and_six_setups():
    assert len(OBJECT_NAMES) == 26
    assert [s.number for s in SETUPS] == [1, 2, 3, 4, 5, 6]
    assert {s.background for s in SETUPS} == {"beige", "white", "desk", "dark", "open_lab"}
    assert UPRIGHT <= set(OBJECT_NAMES)
    assert sum(OBJECTS[n].grayscale for n in OBJECT_NAMES) >= 8


def test_top_or_lateral_depends_on_the_object():
    white = get_setup("white_top_lateral")
    assert approach_for(white, "can") == "lateral" and approach_for(white, "banana") == "top"
    assert approach_for(get_setup("desk_lateral"), "banana") == "lateral"
    assert approach_for(get_setup("open_lab_2"), "banana") == "variable"
    with pytest.raises(ValueError):
        get_setup("kitchen")


def test_variations_are_seeded_and_differ_between_repetitions():
    a, b = draw_variation(1), draw_variation(1)
    c = draw_variation(2)
    assert a == b and a != c
    many = [draw_variation(s) for s in range(50)]
    for attr in ("light_azimuth_deg", "light_elevation_deg", "gain", "noise_sigma", "dx", "dyaw_deg"):
        assert np.std([getattr(v, attr) for v in many]) > 0
    assert all(35 <= v.light_elevation_deg <= 85 for v in many)
    assert all(abs(np.linalg.norm(v.light_direction) - 1) < 1e-9 for v in many)
    with pytest.raises(ValueError):
        draw_variation(-1)
    assert stable_seed("a", 1) == stable_seed("a", 1) != stable_seed("a", 2)


def test_light_and_sensor_are_deterministic_per_frame_and_darken_the_shadow():
    rgb = np.full((120, 160, 3), 150, np.uint8)
    shadow = np.zeros((120, 160), bool)
    shadow[40:80, 40:120] = True
    v = draw_variation(3)
    one = apply_light_and_sensor(rgb, v, shadow, 0)
    assert np.array_equal(one, apply_light_and_sensor(rgb, v, shadow, 0))
    assert not np.array_equal(one, apply_light_and_sensor(rgb, v, shadow, 1))   # fresh noise
    inside, outside = one[50:70, 60:100].mean(), one[:20, :].mean()
    assert inside < outside * (1 - 0.5 * v.shadow_strength)
    assert one.dtype == np.uint8 and one.shape == rgb.shape


def _light_and_sensor_per_frame(rgb, v, shadow, k):
    """The formula computed afresh for each frame (what apply_light_and_sensor caches)."""
    import cv2
    from fastorient.sim.variation import _LUT_STEPS, _NOISE_BANK_SIZE, _noise_bank
    h, w = rgb.shape[:2]
    xs = np.linspace(-1.0, 1.0, w, dtype=np.float32)[None, :]
    ys = np.linspace(-1.0, 1.0, h, dtype=np.float32)[:, None]
    field = (1.0 + v.gradient[0] * xs + v.gradient[1] * ys) * np.float32(v.gain)
    if shadow is not None and shadow.any():
        rows, cols = np.nonzero(shadow)
        r0, r1 = max(rows.min() - 6, 0), min(rows.max() + 7, h)
        c0, c1 = max(cols.min() - 6, 0), min(cols.max() + 7, w)
        soft = cv2.GaussianBlur(shadow[r0:r1, c0:c1].astype(np.float32), (0, 0), 1.5)
        field[r0:r1, c0:c1] *= 1.0 - np.float32(v.shadow_strength) * soft
    gains = field[..., None] * (np.asarray(v.white_balance, np.float32) * np.float32((_LUT_STEPS - 1) / 255.0))
    idx = np.clip(rgb * gains, 0, _LUT_STEPS - 1).astype(np.int16)
    lut = (np.linspace(0.0, 1.0, _LUT_STEPS, dtype=np.float32) ** np.float32(v.gamma)) * np.float32(255.0)
    img = lut[idx]
    start = int(np.random.default_rng([v.noise_seed, int(k)]).integers(_NOISE_BANK_SIZE - img.size))
    img += np.float32(v.noise_sigma) * _noise_bank()[start:start + img.size].reshape(img.shape)
    return np.clip(img + 0.5, 0, 255).astype(np.uint8)


def test_light_and_sensor_with_cached_gains_is_the_per_frame_formula_to_the_bit():
    rng = np.random.default_rng(0)
    rgb = rng.integers(0, 256, (96, 128, 3), dtype=np.uint8)
    for seed in range(6):
        v = draw_variation(seed)
        shadow = np.zeros((96, 128), bool)
        if seed % 3:
            shadow[10 + seed:60, 0:40 + 10 * seed] = True
        for k in (0, 7, 14):
            for sh in (shadow, None):
                assert np.array_equal(apply_light_and_sensor(rgb, v, sh, k),
                                      _light_and_sensor_per_frame(rgb, v, sh, k))


def test_min_jerk_goes_from_0_to_1_smoothly():
    assert min_jerk(0) == 0 and min_jerk(1) == 1 and min_jerk(0.5) == pytest.approx(0.5)
    xs = [min_jerk(t) for t in np.linspace(0, 1, 50)]
    assert all(b >= a for a, b in zip(xs, xs[1:]))


@pytest.mark.parametrize("approach", ["top", "angulated", "variable", "lateral"])
def test_the_reach_runs_from_35_to_20_cm_looking_at_the_object(approach):
    v = draw_variation(5)
    poses = hand_path(approach, CENTRE, TABLE_Z, v.shake, "banana")
    assert len(poses) == 15
    dists = [np.linalg.norm(p - CENTRE) for p, _ in poses]
    assert dists[0] > dists[-1]
    lo = END_DISTANCE - 0.02 if approach != "lateral" else END_DISTANCE - 0.02
    assert lo < dists[-1] < END_DISTANCE + 0.03
    assert START_DISTANCE - 0.03 < dists[0] < START_DISTANCE + 0.04
    for pos, rot in poses:
        assert np.allclose(rot.T @ rot, np.eye(3), atol=1e-9)
        to_obj = (CENTRE - pos) / np.linalg.norm(CENTRE - pos)
        assert math.degrees(math.acos(np.clip(to_obj @ rot[:, 2], -1, 1))) < 12.0   # in view, near the middle
    if approach == "lateral":
        assert all(p[2] >= TABLE_Z + 0.05 - 0.01 for p, _ in poses)
        position, _ = reach_line("lateral", CENTRE, TABLE_Z)
        assert position(0.35)[2] == pytest.approx(position(0.2)[2])          # parallel to the table


def test_the_shake_moves_the_camera_but_a_still_hand_would_not():
    v = draw_variation(7)
    poses = hand_path("top", CENTRE, TABLE_Z, v.shake, "banana")
    position, rot = reach_line("top", CENTRE, TABLE_Z)
    offsets = [np.linalg.norm(p - position(np.linalg.norm(p - CENTRE))) for p, _ in poses]
    assert max(offsets) > 0.0005
    rolls = [math.degrees(math.atan2(r[1, 0], r[0, 0])) for _, r in poses]
    assert np.ptp(rolls) > 0.2


def test_nominal_yaw_is_fixed_per_setup_and_object():
    s = get_setup("beige_top")
    assert nominal_yaw(s, "banana") == nominal_yaw(s, "banana")
    assert nominal_yaw(s, "banana") != nominal_yaw(get_setup("open_lab_1"), "banana")
