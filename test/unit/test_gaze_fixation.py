"""I-DT fixations on the table and blinks from the confidence."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from fastorient.gaze.blink import BlinkDetector
from fastorient.gaze.fixation import FixationConfig, FixationDetector

RATE = 120.0


def _run(detector, points, t0=0.0, rate=RATE):
    events = []
    for i, p in enumerate(points):
        events += detector.add(t0 + i / rate, p)
    return events


def test_a_still_gaze_is_one_fixation_starting_after_min_duration():
    rng = np.random.default_rng(1)
    det = FixationDetector(FixationConfig(max_dispersion=0.01, min_duration=0.15))
    pts = [np.array([0.7, 0.1, 0.74]) + np.r_[rng.normal(0, 0.001, 2), 0] for _ in range(120)]
    events = _run(det, pts)
    assert events, "no fixation"
    first = events[0]
    assert first.ongoing and first.start == 0.0 and first.duration == pytest.approx(0.15, abs=1 / RATE)
    assert all(e.start == 0.0 for e in events) and all(e.dispersion <= 0.01 for e in events)
    assert det.current.duration == pytest.approx(119 / RATE)
    assert det.current.centroid == pytest.approx([0.7, 0.1, 0.74], abs=0.001)
    final = det.flush()
    assert len(final) == 1 and not final[0].ongoing and det.current is None


def test_a_saccade_ends_the_fixation_and_starts_another():
    det = FixationDetector()
    a, b = np.array([0.6, 0.0, 0.74]), np.array([0.9, 0.2, 0.74])
    events = _run(det, [a] * 40 + [(a + b) / 2] * 2 + [b] * 40)
    ended = [e for e in events if not e.ongoing]
    assert len(ended) == 1 and ended[0].centroid == pytest.approx(a) and ended[0].samples == 40
    assert det.current.centroid == pytest.approx(b) and det.current.start == pytest.approx(42 / RATE)


def test_too_short_a_stop_is_no_fixation():
    det = FixationDetector()
    pts = [np.array([0.1 * (i // 10), 0, 0]) for i in range(100)]   # a new place every 83 ms
    assert _run(det, pts) == []


def test_a_gap_ends_the_fixation():
    det = FixationDetector(FixationConfig(max_gap=0.1))
    p = np.array([0.5, 0.5, 0.74])
    events = _run(det, [p] * 30)
    events += det.add(30 / RATE + 0.3, p)                  # 300 ms without samples
    assert [e.ongoing for e in events if not e.ongoing] == [False]
    assert det.current is None


def test_bad_samples_are_refused():
    det = FixationDetector()
    det.add(1.0, [0, 0, 0])
    with pytest.raises(ValueError, match="finite"):
        det.add(1.1, [np.nan, 0, 0])
    with pytest.raises(ValueError, match="older"):
        det.add(0.5, [0, 0, 0])
    with pytest.raises(ValueError, match="max_dispersion"):
        FixationConfig(max_dispersion=0)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-0.05, 0.05), st.floats(-0.05, 0.05)), min_size=5, max_size=150),
       st.floats(0.003, 0.03), st.floats(0.05, 0.3))
def test_every_fixation_respects_its_limits(steps, limit, min_duration):
    """Whatever the gaze does, a reported fixation is within max_dispersion and min_duration."""
    det = FixationDetector(FixationConfig(max_dispersion=limit, min_duration=min_duration))
    pos = np.cumsum(np.array(steps) * 0.2, axis=0)
    events = _run(det, [np.r_[p, 0.0] for p in pos]) + det.flush()
    starts = {}
    for e in events:
        assert e.dispersion <= limit + 1e-12
        assert e.duration >= min_duration - 1e-9
        starts.setdefault(e.start, []).append(e)
    ordered = sorted(starts)
    for s0, s1 in zip(ordered, ordered[1:]):        # fixations never overlap
        assert max(e.end for e in starts[s0]) < s1


def test_a_blink_is_a_short_confidence_drop_between_good_samples():
    det = BlinkDetector(low=0.3, high=0.6, min_duration=0.05, max_duration=0.5)
    conf = [0.95] * 20 + [0.05] * 18 + [0.9] * 10          # 150 ms closed
    blinks = [b for i, c in enumerate(conf) if (b := det.add(i / RATE, c))]
    assert len(blinks) == 1 and blinks[0].duration == pytest.approx(18 / RATE)


@pytest.mark.parametrize("closed, gap", [(3, False), (80, False), (18, True)])
def test_not_blinks(closed, gap):
    det = BlinkDetector(min_duration=0.05, max_duration=0.5, max_gap=0.1)
    t, blinks = 0.0, []
    for c in [0.95] * 10 + [0.0] * closed + [0.95] * 10:
        t += 0.3 if gap and c == 0.0 and not blinks and t < 10 / RATE + 0.01 else 1 / RATE
        if b := det.add(t, c):
            blinks.append(b)
    assert blinks == []      # 25 ms: a glitch; 670 ms: eyes closed, not a blink; a gap: lost tracking
