"""KeyboardTeleop: keys -> the virtual pad (axes with joy's signs, deadman, one-message pulses),
hold time, stop, speed steps, quit; and that teleop_node's mapper reads that pad as intended."""
import pytest

from fastorient.teleop.joystick import JoystickConfig, JoystickMapper
from fastorient.teleop.keyboard import (CANCEL, DEADMAN, GRASP, HELP, PAD, TOGGLE, WRIST_CCW, WRIST_CW,
                                        KeyboardConfig, KeyboardTeleop, camera_to_axes)

# teleop_node with the keyboard pad and the common scales of config/teleop_joy.yaml.
MAPPER_CONFIG = dict(PAD, scale_linear={"x": -0.05, "y": -0.05, "z": 0.05}, deadzone=0.0, timeout=0.12)


@pytest.fixture
def keys():
    return KeyboardTeleop(KeyboardConfig(speed=0.5, min_speed=0.2, max_speed=0.8, hold_time=0.3))


@pytest.mark.parametrize("key, camera", [("w", (0, -1, 0)), ("s", (0, 1, 0)), ("a", (-1, 0, 0)),
                                         ("D", (1, 0, 0)), ("r", (0, 0, 1)), ("f", (0, 0, -1)),
                                         ("up", (0, -1, 0)), ("left", (-1, 0, 0))])
def test_motion_keys_through_teleop_nodes_mapper(keys, key, camera):
    keys.press(key, t=0.0)
    axes, buttons = keys.pad(0.0)
    assert len(axes) == PAD["axes_count"] and len(buttons) == PAD["buttons_count"]
    assert buttons[DEADMAN] == 1 and sum(buttons) == 1
    cmd = JoystickMapper(JoystickConfig(**MAPPER_CONFIG)).update(axes, buttons, 0.0)
    assert cmd.problem == "" and cmd.enabled
    assert cmd.linear == pytest.approx(tuple(0.5 * 0.05 * c for c in camera))


def test_axes_use_joys_signs():
    assert camera_to_axes((1.0, 0.0, 0.0), 0.5) == [-0.5, 0.0, 0.0]     # right = axis 0 negative
    assert camera_to_axes((0.0, -1.0, 1.0), 1.0) == [0.0, 1.0, 1.0]     # up and forward positive


def test_motion_stops_hold_time_after_the_last_repeat_and_on_space(keys):
    keys.press("d", 0.0)
    keys.press("d", 0.2)                       # a terminal repeat
    assert keys.pad(0.45)[1][DEADMAN] == 1
    axes, buttons = keys.pad(0.55)
    assert axes == [0.0, 0.0, 0.0] and buttons == [0] * 6
    keys.press("d", 1.0)
    keys.press(" ", 1.05)
    assert keys.pad(1.1) == ([0.0, 0.0, 0.0], [0] * 6)


def test_wrist_keys_hold_their_button_with_the_deadman(keys):
    keys.press("z", 0.0)
    axes, buttons = keys.pad(0.1)
    assert axes == [0.0, 0.0, 0.0] and buttons[WRIST_CCW] == 1 and buttons[DEADMAN] == 1
    keys.press("x", 0.2)
    buttons = keys.pad(0.25)[1]
    assert buttons[WRIST_CW] == 1 and buttons[WRIST_CCW] == 0
    assert keys.pad(0.6)[1] == [0] * 6
    m = JoystickMapper(JoystickConfig(**MAPPER_CONFIG))
    keys.press("z", 1.0)
    assert m.update(*keys.pad(1.0), 1.0).wrist_rate == pytest.approx(0.5)


def test_pulses_go_out_once_as_rising_edges(keys):
    m = JoystickMapper(JoystickConfig(**MAPPER_CONFIG))
    m.update(*keys.pad(0.0), 0.0)
    for key, button, edge in (("g", GRASP, "grasp"), ("c", CANCEL, "cancel"), ("t", TOGGLE, "toggle_auto_wrist")):
        keys.press(key, 0.1)
        axes, buttons = keys.pad(0.1)
        assert buttons[button] == 1
        assert getattr(m.update(axes, buttons, 0.1), edge)
        again = keys.pad(0.15)
        assert again[1][button] == 0
        assert not getattr(m.update(*again, 0.15), edge)


def test_grasp_stops_the_users_motion(keys):
    keys.press("w", 0.0)
    keys.press("g", 0.1)
    axes, buttons = keys.pad(0.1)
    assert axes == [0.0, 0.0, 0.0] and buttons[DEADMAN] == 0 and buttons[GRASP] == 1


def test_speed_steps_are_bounded(keys):
    for _ in range(10):
        keys.press("+", 0.0)
    assert keys.speed == pytest.approx(0.8)
    for _ in range(10):
        keys.press("-", 0.0)
    assert keys.speed == pytest.approx(0.2)
    keys.press("r", 1.0)
    assert keys.pad(1.0)[0] == pytest.approx([0.0, 0.0, 0.2])


def test_quit_unknown_and_help(keys):
    keys.press("w", 0.0)
    keys.press("y", 0.1)
    assert keys.pad(0.1)[1][DEADMAN] == 1 and not keys.quit_requested
    for key in ("q", "\x1b", "\x03"):
        k = KeyboardTeleop()
        k.press("w", 0.0)
        k.press(key, 0.1)
        assert k.quit_requested and k.pad(0.1) == k.released()
    for text in ("w / s", "z / x", "grasp", "automatic wrist", "quit"):
        assert text in HELP


@pytest.mark.parametrize("kwargs", [dict(speed=1.0, max_speed=0.8), dict(max_speed=1.5, speed=1.2),
                                    dict(min_speed=0.0), dict(hold_time=0.0)])
def test_bad_config(kwargs):
    with pytest.raises(ValueError):
        KeyboardConfig(**kwargs)
