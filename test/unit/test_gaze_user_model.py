"""The simulated gaze user: fixational noise, the calibration offset, saccades, refixations, blinks,
lost samples; and the gaze stream that filters, times and maps a tracker's samples."""
import math

import numpy as np
import pytest

from fastorient.gaze.blink import BlinkDetector
from fastorient.gaze.sample import GazeSample
from fastorient.gaze.stream import GazeStream
from fastorient.gaze.surface import SurfaceMap
from fastorient.gaze.user_model import GazeUser, UserModelConfig, angle_deg, turn

QUIET = dict(blink_rate=0.0, loss_probability=0.0, loss_burst_rate=0.0, glance_rate=0.0)
A = np.array([0.0, 0.2, 1.0])
B = np.array([0.3, 0.1, 1.0])


def _samples(user, seconds, t0=0.0, rate=120.0):
    return [(t0 + i / rate, user.sample(t0 + i / rate)) for i in range(int(seconds * rate))]


def test_fixational_noise_is_small_and_the_offset_is_the_users():
    cfg = UserModelConfig(calibration_offset_deg=0.8, **QUIET)
    user = GazeUser(cfg, np.random.default_rng(3))
    user.look_at("a", A[None, :])
    errors = np.array([angle_deg(s.direction, A) for _, s in _samples(user, 3.0)])
    assert np.all(errors < 0.8 + 1.0)
    assert np.median(errors) == pytest.approx(0.8, abs=0.35)
    # sample to sample: the tracker's noise
    later = _samples(user, 1.0, 3.0)
    d = [angle_deg(a.direction, b.direction) for (_, a), (_, b) in zip(later[:-1], later[1:])]
    assert np.median(d) < 0.2


def test_the_same_seed_gives_the_same_user():
    runs = []
    for _ in range(2):
        user = GazeUser(UserModelConfig(), np.random.default_rng(7))
        user.look_at("a", np.stack([A, B]))
        runs.append([None if s is None else tuple(s.direction) for _, s in _samples(user, 2.0)])
    assert runs[0] == runs[1]


def test_a_new_target_is_reached_by_a_saccade():
    cfg = UserModelConfig(calibration_offset_deg=0.0, landing_deg=0.0, fixation_duration=(5, 5), **QUIET)
    user = GazeUser(cfg, np.random.default_rng(1))
    user.look_at("a", A[None, :])
    _samples(user, 0.5)
    user.look_at("b", B[None, :])
    after = _samples(user, 0.5, t0=0.5)
    amplitude = angle_deg(A, B)
    arrive = next(t for t, s in after if angle_deg(s.direction, B) < 0.5)
    assert 0.5 < arrive <= 0.5 + 0.02 + amplitude / cfg.saccade_speed + 2 / 120
    mid = [s for t, s in after if t < arrive]
    assert mid and all(angle_deg(s.direction, A) + angle_deg(s.direction, B) < amplitude + 1.0 for s in mid)


def test_refixations_visit_the_points_of_interest():
    cfg = UserModelConfig(calibration_offset_deg=0.0, fixation_duration=(0.2, 0.3), **QUIET)
    user = GazeUser(cfg, np.random.default_rng(2))
    pts = np.stack([A, A + [0.05, 0, 0], A - [0.05, 0, 0]])
    user.look_at("obj", pts)
    nearest = {int(np.argmin([angle_deg(s.direction, p) for p in pts])) for _, s in _samples(user, 4.0)}
    assert nearest == {0, 1, 2}


def test_blinks_drop_the_confidence_and_the_detector_finds_them():
    cfg = UserModelConfig(blink_rate=0.0, loss_probability=0.0, loss_burst_rate=0.0, glance_rate=0.0)
    user = GazeUser(cfg, np.random.default_rng(4))
    user.look_at("a", A[None, :])
    user.double_blink(1.0)
    det = BlinkDetector()
    blinks = [b for t, s in _samples(user, 3.0) if (b := det.add(t, s.confidence))]
    assert len(blinks) == 2 and 1.0 <= blinks[0].start < 1.02
    assert blinks[1].start - blinks[0].end == pytest.approx(cfg.double_blink_gap, abs=0.02)
    spontaneous = GazeUser(UserModelConfig(blink_rate=0.5, loss_probability=0.0, loss_burst_rate=0.0),
                           np.random.default_rng(5))
    spontaneous.look_at("a", A[None, :])
    low = [s for _, s in _samples(spontaneous, 20.0) if s is not None and s.confidence < 0.3]
    assert low and all(s.blinking for s in low)


def test_lost_samples_and_bursts():
    cfg = UserModelConfig(loss_probability=0.05, loss_burst_rate=0.2, loss_burst_duration=(0.2, 0.2),
                          blink_rate=0.0, glance_rate=0.0)
    user = GazeUser(cfg, np.random.default_rng(6))
    user.look_at("a", A[None, :])
    got = _samples(user, 30.0)
    lost = sum(s is None for _, s in got) / len(got)
    assert 0.05 < lost < 0.05 + 0.2 * 0.2 * 2 + 0.02
    # a burst: at least 20 consecutive missing samples somewhere
    run = best = 0
    for _, s in got:
        run = run + 1 if s is None else 0
        best = max(best, run)
    assert best >= 20


def test_looking_nowhere_gives_no_samples():
    user = GazeUser(UserModelConfig(**QUIET), np.random.default_rng(0))
    user.look_at("none", None)
    assert all(s is None for _, s in _samples(user, 0.5))


def test_turn_is_a_rotation():
    d = np.array([0.0, 0.0, 1.0])
    assert angle_deg(turn(d, 1.0, 0.0), d) == pytest.approx(1.0)
    assert np.linalg.norm(turn(d, 3.0, -2.0)) == pytest.approx(1.0)


SURFACE = SurfaceMap([[0.0, 0.0, 0.74], [1.0, 0.0, 0.74], [1.0, 1.0, 0.74], [0.0, 1.0, 0.74]])


def test_the_stream_maps_accepted_samples_and_says_why_others_are_not():
    stream = GazeStream(SURFACE, min_confidence=0.6, max_age=0.5)
    samples = [GazeSample(0.25, 0.5, 0.9, True, 10.00), GazeSample(0.25, 0.5, 0.4, True, 10.01),
               GazeSample(1.2, 0.5, 0.9, False, 10.02), GazeSample(0.3, 0.6, 0.9, True, 10.03)]
    out = stream.process(samples, arrival=100.05)
    assert [gp.reason for gp in out.points] == ["", "low confidence", "off surface", ""]
    assert out.points[0].point == pytest.approx([0.25, 0.5, 0.74])
    assert out.points[3].age == pytest.approx(0.0, abs=1e-9)    # the newest: the least delayed
    assert out.points[0].age == pytest.approx(0.03, abs=1e-9)   # 30 ms older than the newest
    late = stream.process([GazeSample(0.5, 0.5, 0.9, True, 10.04)], arrival=101.0)  # 0.9 s late
    assert late.points[0].reason == "stale" and not late.points[0].accepted
    assert stream.counts == {"accepted": 2, "off surface": 1, "low confidence": 1, "stale": 1}


def test_the_stream_reports_blinks():
    stream = GazeStream(SURFACE, blinks=BlinkDetector())
    conf = [0.9] * 10 + [0.05] * 20 + [0.9] * 10
    samples = [GazeSample(0.5, 0.5, c, True, i / 120) for i, c in enumerate(conf)]
    out = stream.process(samples, arrival=40 / 120)
    assert len(out.blinks) == 1 and out.blinks[0].duration == pytest.approx(20 / 120)
    # in the local clock: the newest sample (39/120) arrived at 40/120
    assert math.isclose(out.blinks[0].start, 11 / 120, abs_tol=1e-9)


def test_a_sample_without_a_timestamp_is_taken_as_just_arrived():
    stream = GazeStream(SURFACE)
    out = stream.process([GazeSample(0.5, 0.5, 0.9, True, math.nan)], arrival=7.0)
    assert out.points[0].accepted and out.points[0].age == 0.0
