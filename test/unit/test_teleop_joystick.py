"""JoystickMapper: deadman, deadzone, scaling, cap, staleness, malformed input, the layout check,
button edges, the auto-wrist toggle and the wrist buttons; a property test over Joy messages
from outside (any lengths, any values)."""
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fastorient.teleop.joystick import JoystickConfig, JoystickMapper, apply_deadzone, cap_speed

# An 8-axis, 11-button pad at rest (triggers at +1, as joy reports them).
REST_AXES = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0]
DEADMAN, TURBO, GRASP, CANCEL = 4, 5, 0, 1
TOGGLE, CCW, CW = 6, 2, 3


def buttons(*pressed, n=11):
    return [1 if i in pressed else 0 for i in range(n)]


def axes(**values):
    a = list(REST_AXES)
    for index, v in values.items():
        a[int(index[1:])] = v
    return a


@pytest.fixture
def mapper():
    return JoystickMapper(JoystickConfig(deadzone=0.1, timeout=0.5, max_speed=1.0))


def test_apply_deadzone_is_smooth_and_clipped():
    assert apply_deadzone(0.05, 0.1) == 0.0
    assert apply_deadzone(-0.1, 0.1) == 0.0
    assert apply_deadzone(0.55, 0.1) == pytest.approx(0.5)
    assert apply_deadzone(-1.0, 0.1) == pytest.approx(-1.0)
    assert apply_deadzone(3.0, 0.1) == pytest.approx(1.0)
    assert apply_deadzone(0.3, 0.0) == pytest.approx(0.3)
    with pytest.raises(ValueError):
        apply_deadzone(0.5, 1.0)


def test_no_deadman_no_motion(mapper):
    cmd = mapper.update(axes(a0=1.0, a1=1.0, a4=1.0), buttons(), t=0.0)
    assert cmd.linear == (0.0, 0.0, 0.0)
    assert not cmd.enabled and not cmd.moving


def test_deadman_maps_axes_to_camera_frame(mapper):
    # Left stick full left and up, right stick full up: camera left (-x), up (-y), forward (+z).
    cmd = mapper.update(axes(a0=1.0, a1=1.0, a4=1.0), buttons(DEADMAN), t=0.0)
    assert cmd.enabled
    assert cmd.linear == pytest.approx((-0.05, -0.05, 0.05))


def test_deadzone_then_linear_scaling(mapper):
    assert mapper.update(axes(a0=0.08), buttons(DEADMAN), t=0.0).linear == (0.0, 0.0, 0.0)
    cmd = mapper.update(axes(a0=-0.55), buttons(DEADMAN), t=0.1)
    assert cmd.linear == pytest.approx((0.025, 0.0, 0.0))


def test_turbo_uses_turbo_scales_and_is_a_deadman(mapper):
    cmd = mapper.update(axes(a4=-1.0), buttons(TURBO), t=0.0)
    assert cmd.enabled
    assert cmd.linear == pytest.approx((0.0, 0.0, -0.1))


def test_speed_cap_keeps_direction():
    m = JoystickMapper(JoystickConfig(max_speed=0.06))
    cmd = m.update(axes(a0=1.0, a1=1.0, a4=1.0), buttons(DEADMAN), t=0.0)
    norm = math.sqrt(sum(v * v for v in cmd.linear))
    assert norm == pytest.approx(0.06)
    assert cmd.linear[0] == pytest.approx(cmd.linear[1]) and cmd.linear[0] == pytest.approx(-cmd.linear[2])
    assert cap_speed((0.0, 0.0, 0.0), 0.1) == (0.0, 0.0, 0.0)


def test_release_deadman_stops_at_once(mapper):
    assert mapper.update(axes(a0=1.0), buttons(DEADMAN), t=0.0).moving
    cmd = mapper.update(axes(a0=1.0), buttons(), t=0.05)
    assert not cmd.moving and not cmd.enabled


def test_staleness_zeroes_a_held_command(mapper):
    mapper.update(axes(a1=-1.0), buttons(DEADMAN), t=10.0)
    assert mapper.command(10.4).linear == pytest.approx((0.0, 0.05, 0.0))
    stale = mapper.command(10.6)
    assert stale.stale and not stale.moving and not stale.enabled
    assert JoystickMapper().command(0.0).stale   # nothing received yet


def test_rising_edges_only(mapper):
    assert not mapper.update(axes(), buttons(), t=0.0).grasp
    assert mapper.update(axes(), buttons(GRASP), t=0.1).grasp
    assert not mapper.update(axes(), buttons(GRASP), t=0.2).grasp      # held
    assert not mapper.command(0.25).grasp                              # timer repeats no edge
    assert not mapper.update(axes(), buttons(), t=0.3).grasp           # released
    assert mapper.update(axes(), buttons(GRASP, CANCEL), t=0.4).cancel
    assert not mapper.update(axes(), buttons(GRASP, CANCEL), t=0.5).cancel


def test_first_message_and_stale_gap_only_set_the_reference(mapper):
    assert not mapper.update(axes(), buttons(GRASP), t=0.0).grasp     # already held at start
    mapper.update(axes(), buttons(), t=0.1)
    # Pressed after a gap longer than the timeout: unknown history -> not a press.
    assert not mapper.update(axes(), buttons(GRASP), t=5.0).grasp
    mapper.update(axes(), buttons(), t=5.1)
    assert mapper.update(axes(), buttons(GRASP), t=5.2).grasp


def test_nan_axes_give_no_motion_and_no_edges(mapper):
    mapper.update(axes(), buttons(), t=0.0)
    bad = axes(a0=float("nan"))
    cmd = mapper.update(bad, buttons(DEADMAN, GRASP), t=0.1)
    assert not cmd.moving and not cmd.grasp and not cmd.enabled
    assert "non-finite" in cmd.problem
    assert not mapper.command(0.15).moving
    # The next good message sets the reference again: still-held grasp is not a new press.
    assert not mapper.update(axes(), buttons(DEADMAN, GRASP), t=0.2).grasp


def test_short_messages_read_as_zero_when_the_layout_is_not_checked():
    m = JoystickMapper(JoystickConfig(axes_count=0, buttons_count=0))
    cmd = m.update([1.0], [0, 0, 0, 0, 1], t=0.0)   # axes 1 and 4 missing
    assert cmd.enabled and cmd.linear == pytest.approx((-0.05, 0.0, 0.0))
    cmd = m.update([1.0, 1.0], [1], t=0.01)          # deadman index missing
    assert not cmd.enabled and not cmd.moving


@pytest.mark.parametrize("n_axes, n_buttons", [(2, 5), (2, 11), (8, 5), (9, 11), (8, 12), (0, 0)])
def test_a_message_of_another_layout_is_rejected(mapper, n_axes, n_buttons):
    # Today's bug: a Joy with 2 axes (and the deadman) moved the arm.
    cmd = mapper.update([1.0] * n_axes, [1] * n_buttons, t=0.0)
    assert not cmd.moving and not cmd.enabled and not cmd.grasp and not cmd.stale
    assert "wrong layout" in cmd.problem and ("(the pad has 8)" in cmd.problem or "(the pad has 11)" in cmd.problem)
    assert not mapper.command(0.01).moving
    # The next good message only sets the button reference: a grasp held through is no press.
    assert not mapper.update(axes(), buttons(GRASP), t=0.02).grasp
    assert mapper.update(axes(a0=1.0), buttons(DEADMAN), t=0.03).moving


def test_buttons_other_than_0_or_1_are_malformed(mapper):
    mapper.update(axes(), buttons(), t=0.0)
    bad = buttons(DEADMAN, GRASP)
    bad[DEADMAN] = 2
    cmd = mapper.update(axes(a0=1.0), bad, t=0.01)
    assert not cmd.moving and not cmd.grasp and "0/1" in cmd.problem


def test_auto_wrist_toggle_is_a_rising_edge(mapper):
    assert not mapper.update(axes(), buttons(TOGGLE), t=0.0).toggle_auto_wrist   # held at start
    assert not mapper.update(axes(), buttons(), t=0.05).toggle_auto_wrist
    assert mapper.update(axes(), buttons(TOGGLE), t=0.1).toggle_auto_wrist
    assert not mapper.update(axes(), buttons(TOGGLE), t=0.15).toggle_auto_wrist   # held
    assert not mapper.command(0.2).toggle_auto_wrist


def test_wrist_buttons_need_the_deadman(mapper):
    assert mapper.update(axes(), buttons(CCW), t=0.0).wrist_rate == 0.0
    cmd = mapper.update(axes(), buttons(DEADMAN, CCW), t=0.05)
    assert cmd.wrist_rate == pytest.approx(0.5) and cmd.moving and cmd.linear == (0.0, 0.0, 0.0)
    assert mapper.update(axes(), buttons(DEADMAN, CW), t=0.1).wrist_rate == pytest.approx(-0.5)
    assert mapper.update(axes(), buttons(DEADMAN, CW, CCW), t=0.15).wrist_rate == 0.0
    assert mapper.update(axes(), buttons(TURBO, CW), t=0.2).wrist_rate == pytest.approx(-0.5)   # no turbo
    assert mapper.command(0.3).wrist_rate == pytest.approx(-0.5)            # held while fresh
    assert mapper.command(0.8).wrist_rate == 0.0                            # stale
    m = JoystickMapper(JoystickConfig(scale_wrist=0.2))
    assert m.update(axes(a4=1.0), buttons(DEADMAN, CCW), t=0.0).wrist_rate == pytest.approx(0.2)


def test_default_timeout_and_layout_are_the_xbox_pad_at_20_hz():
    c = JoystickConfig()
    assert (c.axes_count, c.buttons_count) == (8, 11)
    assert 0.05 < c.timeout < 0.2      # beats joy_node's 20 Hz autorepeat, under the 0.2 s stop


# A Joy message from outside: any lengths (around the pad's), any values (NaN, inf, huge,
# buttons that are not 0/1).
AXIS_VALUES = st.one_of(st.floats(-1.0, 1.0), st.floats(allow_nan=True, allow_infinity=True))
BUTTON_VALUES = st.one_of(st.integers(0, 1), st.integers(-3, 3))
MESSAGES = st.tuples(st.lists(AXIS_VALUES, min_size=0, max_size=12),
                     st.lists(BUTTON_VALUES, min_size=0, max_size=16))


def fits(cfg, axes_in, buttons_in):
    return ((not cfg.axes_count or len(axes_in) == cfg.axes_count)
            and (not cfg.buttons_count or len(buttons_in) == cfg.buttons_count))


def deadman_held(cfg, buttons_in):
    return any(0 <= b < len(buttons_in) and buttons_in[b] == 1
               for b in (cfg.enable_button, cfg.enable_turbo_button))


@settings(max_examples=300, deadline=None)
@given(st.lists(MESSAGES, min_size=1, max_size=8), st.sampled_from([(8, 11), (6, 17), (0, 11), (3, 6)]))
def test_no_motion_unless_the_layout_fits_and_the_deadman_is_held(msgs, layout):
    cfg = JoystickConfig(axes_count=layout[0], buttons_count=layout[1],
                         **({"axis_linear": {"x": 0, "y": 1, "z": 2}, "enable_button": 0,
                             "enable_turbo_button": -1, "grasp_button": 1, "cancel_button": 2,
                             "auto_wrist_button": 3, "wrist_ccw_button": 4, "wrist_cw_button": 5}
                            if layout == (3, 6) else {}))
    m = JoystickMapper(cfg)
    for i, (axes_in, buttons_in) in enumerate(msgs):
        t = 0.05 * i
        cmd = m.update(axes_in, buttons_in, t)
        ok = (fits(cfg, axes_in, buttons_in) and all(math.isfinite(a) for a in axes_in)
              and all(b in (0, 1) for b in buttons_in))
        if cmd.moving or cmd.enabled:
            assert ok and deadman_held(cfg, buttons_in), (axes_in, buttons_in, cmd)
        if cmd.grasp or cmd.cancel or cmd.toggle_auto_wrist:
            assert ok, (axes_in, buttons_in, cmd)
        if not ok:
            assert cmd.problem and not cmd.moving
        assert all(math.isfinite(v) for v in cmd.linear) and math.isfinite(cmd.wrist_rate)
        assert math.sqrt(sum(v * v for v in cmd.linear)) <= cfg.max_speed + 1e-12
        held = m.command(t + 0.01)
        assert held.moving == cmd.moving and not held.grasp
        assert not m.command(t + cfg.timeout + 0.01).moving


def test_no_deadman_mode():
    m = JoystickMapper(JoystickConfig(require_enable_button=False))
    assert m.update(axes(a0=1.0), buttons(), t=0.0).moving


@pytest.mark.parametrize("kwargs", [
    dict(deadzone=1.0), dict(timeout=0.0), dict(max_speed=-1.0), dict(grasp_button=4),
    dict(axis_linear={"x": 0, "roll": 3}), dict(scale_linear={"x": float("inf")}),
    dict(axis_linear={"x": -1}), dict(enable_button=-1, enable_turbo_button=-1),
    dict(auto_wrist_button=0), dict(wrist_ccw_button=4), dict(wrist_cw_button=2),
    dict(wrist_ccw_button=7, wrist_cw_button=7), dict(scale_wrist=0.0), dict(scale_wrist=float("nan")),
    dict(axes_count=-1), dict(buttons_count=2.5), dict(axes_count=4),       # axis 4 outside 4 axes
    dict(buttons_count=6),                                                   # auto wrist 6 outside
])
def test_bad_config_is_refused(kwargs):
    with pytest.raises(ValueError):
        JoystickConfig(**kwargs)
