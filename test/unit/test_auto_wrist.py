"""Automatic wrist control (teleop/auto_wrist.py): filter, bands, hysteresis, holds, freeze."""
import math

import pytest
from hypothesis import given, settings, strategies as st

from fastorient.teleop.auto_wrist import (AutoWrist, AutoWristConfig, JointHistory, Observation,
                                          nearest_equivalent)
from fastorient.control.wrist import WristLimits

SIZE = (640, 480)


def obs(angle, centroid=(320.0, 240.0), **kw):
    base = dict(found=True, gripper_angle=angle, centroid=centroid, area=5000.0,
                bbox_size=(120.0, 40.0), image_size=SIZE)
    base.update(kw)
    return Observation(**base)


def run(aw, wrist, t, dt=0.05):
    """One control tick: the wrist follows the set-point exactly (an ideal bridge)."""
    out = aw.command(wrist, t, dt)
    return out, (out.setpoint if out.setpoint is not None else wrist)


def test_turns_to_the_gripper_angle_and_settles():
    aw = AutoWrist(AutoWristConfig(max_rate=1.0))
    wrist, t = 0.2, 0.0
    for _ in range(200):
        # turning the wrist by d turns the image by +d on screen (image_sign +1)
        aw.observe(obs(math.radians(40.0) + (wrist - 0.2)), wrist, t)
        out, wrist = run(aw, wrist, t)
        t += 0.05
    assert wrist == pytest.approx(0.2 - math.radians(40.0), abs=math.radians(1.0))
    assert out.reason == "aligned" and not out.tracking
    assert abs(out.error) <= math.radians(1.0)


def test_rate_limit():
    aw = AutoWrist(AutoWristConfig(max_rate=0.5))
    aw.observe(obs(math.radians(60.0)), 0.0, 0.0)
    out = aw.command(0.0, 0.01, 0.1)
    assert out.setpoint == pytest.approx(-0.05)   # 0.5 rad/s x 0.1 s toward -60 deg


def test_deadband_does_not_start_but_settle_band_stops():
    cfg = AutoWristConfig(deadband=math.radians(3.0), settle_band=math.radians(1.0))
    aw = AutoWrist(cfg)
    aw.observe(obs(math.radians(2.0)), 0.0, 0.0)
    out = aw.command(0.0, 0.0, 0.05)
    assert out.setpoint is None and out.reason == "aligned"
    aw.observe(obs(math.radians(10.0)), 0.0, 0.1)
    assert aw.command(0.0, 0.1, 0.05).setpoint is not None
    # once moving, a 2 degree error keeps it moving (hysteresis)
    aw.observe(obs(math.radians(2.0)), 0.0, 0.2)
    for _ in range(4):
        aw.observe(obs(math.radians(2.0)), 0.0, 0.2)
    assert aw.command(0.0, 0.2, 0.05).setpoint is not None


@pytest.mark.parametrize("bad,reason", [
    (dict(found=False), "not_found"),
    (dict(is_round=True), "round"),
    (dict(gripper_angle=math.nan), "bad_frame"),
    (dict(centroid=(math.inf, 3.0)), "bad_frame"),
])
def test_holds_still_with_one_cancel(bad, reason):
    aw = AutoWrist()
    aw.observe(obs(0.8), 0.0, 0.0)
    assert aw.command(0.0, 0.0, 0.05).setpoint is not None
    aw.observe(obs(0.8, **bad), 0.0, 0.1)
    first = aw.command(0.0, 0.1, 0.05)
    second = aw.command(0.0, 0.15, 0.05)
    assert first.setpoint is None and first.cancel and first.reason == reason
    assert second.setpoint is None and not second.cancel


def test_no_joint_angle_at_the_frame_holds():
    aw = AutoWrist()
    assert aw.observe(obs(0.8), None, 0.0) == "no_joints"
    assert aw.command(0.0, 0.0, 0.05).setpoint is None


def test_stale_frames_hold():
    aw = AutoWrist(AutoWristConfig(max_frame_age=0.5))
    aw.observe(obs(0.8), 0.0, 0.0)
    assert aw.command(0.0, 0.4, 0.05).setpoint is not None
    out = aw.command(0.0, 0.6, 0.05)
    assert out.setpoint is None and out.reason == "stale" and out.cancel


def test_a_jump_to_another_region_needs_switch_frames():
    aw = AutoWrist(AutoWristConfig(switch_frames=3))
    for i in range(5):
        aw.observe(obs(0.5), 0.0, i * 0.05)
    first = aw.command(0.0, 0.25, 0.05).target
    assert first == pytest.approx(-0.5)
    assert aw.observe(obs(-0.4, centroid=(50.0, 60.0)), 0.0, 0.3) == "switching"
    assert aw.command(0.0, 0.3, 0.05).setpoint is None
    assert aw.observe(obs(-0.4, centroid=(52.0, 61.0)), 0.0, 0.35) == "switching"
    assert aw.observe(obs(-0.4, centroid=(53.0, 62.0)), 0.0, 0.4) == "track"
    assert aw.command(0.0, 0.4, 0.05).target == pytest.approx(0.4)


def test_a_single_outlier_region_does_not_move_the_target():
    aw = AutoWrist()
    for i in range(5):
        aw.observe(obs(0.5), 0.0, i * 0.05)
    aw.observe(obs(-1.2, centroid=(600.0, 20.0)), 0.0, 0.3)
    aw.observe(obs(0.5), 0.0, 0.35)
    assert aw.command(0.0, 0.35, 0.05).target == pytest.approx(-0.5)


def test_axial_filter_across_the_seam():
    aw = AutoWrist()
    for i, a in enumerate([89, -89, 88, -88, 90]):
        aw.observe(obs(math.radians(a)), 0.0, i * 0.05)
    out = aw.command(0.0, 0.25, 0.05)
    assert abs(abs(out.target) - math.pi / 2) < math.radians(2.0)
    assert out.gripper_angle == pytest.approx(math.radians(89.0), abs=math.radians(2.0)) or \
        out.gripper_angle == pytest.approx(math.radians(-89.0), abs=math.radians(2.0))


@pytest.mark.parametrize("kw,reason", [
    (dict(distance=0.10), "frozen:near"),
    (dict(area=0.5 * 640 * 480), "frozen:fills_view"),
    (dict(bbox_size=(639.0, 100.0)), "frozen:fills_view"),
])
def test_freeze_near_and_full_view(kw, reason):
    aw = AutoWrist(AutoWristConfig(freeze_distance=0.15))
    aw.observe(obs(0.6), 0.0, 0.0)
    aw.observe(obs(0.6, **kw), 0.0, 0.05)
    out = aw.command(0.0, 0.05, 0.05)
    assert out.setpoint is None and out.reason == reason


def test_freeze_hysteresis():
    aw = AutoWrist(AutoWristConfig(freeze_distance=0.15, freeze_margin=0.2))
    aw.observe(obs(0.6, distance=0.14), 0.0, 0.0)
    assert aw.observe(obs(0.6, distance=0.16), 0.0, 0.05) == "frozen:near"   # within the margin
    assert aw.observe(obs(0.6, distance=0.19), 0.0, 0.1) == "track"


def test_off_and_paused():
    aw = AutoWrist()
    aw.observe(obs(0.8), 0.0, 0.0)
    assert aw.command(0.0, 0.0, 0.05).setpoint is not None
    aw.set_enabled(False)
    out = aw.command(0.0, 0.05, 0.05)
    assert out.reason == "off" and out.cancel and out.setpoint is None
    aw.set_enabled(True)
    aw.set_paused(True)
    aw.observe(obs(0.8), 0.0, 0.1)
    out = aw.command(0.0, 0.1, 0.05)
    assert out.reason == "paused:grasp" and not out.cancel and out.setpoint is None
    aw.set_paused(False)
    out = aw.command(0.0, 0.15, 0.05)    # the track started over: nothing to follow yet
    assert out.setpoint is None and not out.cancel


def test_targets_stay_within_limits():
    limits = WristLimits(-0.5, 0.5)
    aw = AutoWrist(AutoWristConfig(limits=limits))
    aw.observe(obs(math.radians(-80.0)), 0.4, 0.0)    # wants 0.4 + 1.40 = 1.80 -> 1.80 - pi = -1.34: out
    out = aw.command(0.4, 0.0, 0.05)
    assert out.setpoint is None and out.reason == "limits"


def test_joint_history_interpolates_and_bounds():
    h = JointHistory(horizon=1.0)
    for i in range(30):
        h.add(i * 0.1, i * 0.01)
    assert h.at(2.05) == pytest.approx(0.205)
    assert h.at(2.95) == pytest.approx(0.29)
    assert h.at(3.5) is None              # beyond the newest by more than the tolerance
    assert h.at(1.0) is None              # dropped (older than the horizon)
    h.add(1.0, 5.0)                        # out of order: ignored
    assert h.latest() == pytest.approx(0.29)


@settings(max_examples=200, deadline=None)
@given(angle=st.floats(-10, 10), anchor=st.floats(-6, 6))
def test_nearest_equivalent_is_the_same_axis_and_nearest(angle, anchor):
    limits = WristLimits()
    e = nearest_equivalent(angle, anchor, limits)
    assert e is not None and limits.lower <= e <= limits.upper
    k = (e - angle) / math.pi
    assert abs(k - round(k)) < 1e-6
    others = [e + j * math.pi for j in range(-6, 7)]
    assert all(abs(c - anchor) >= abs(e - anchor) - 1e-9 for c in others
               if limits.lower <= c <= limits.upper)


@settings(max_examples=300, deadline=None)
@given(found=st.booleans(), angle=st.floats(allow_nan=True, allow_infinity=True),
       u=st.floats(allow_nan=True, allow_infinity=True), v=st.floats(-1e6, 1e6),
       area=st.floats(allow_nan=True, allow_infinity=True), wrist=st.one_of(st.none(), st.floats(-6, 6)),
       rnd=st.booleans())
def test_any_input_gives_a_finite_bounded_setpoint_or_none(found, angle, u, v, area, wrist, rnd):
    aw = AutoWrist()
    o = Observation(found, angle, rnd, (u, v), area, (10.0, 10.0), SIZE)
    aw.observe(o, wrist, 0.0)
    out = aw.command(0.0 if wrist is None else wrist, 0.0, 0.05)
    if out.setpoint is not None:
        assert math.isfinite(out.setpoint)
        assert abs(out.setpoint - (wrist or 0.0)) <= aw.config.max_lead + 1e-9
