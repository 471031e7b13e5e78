"""config/pads/*.yaml and config/teleop_joy.yaml: one home per fact, every pad a valid layout,
the code's defaults are the xbox pad's, the keyboard pad is keyboard_teleop's; teleop_joy.launch
offers exactly these pads; and for every pad, Joy messages from outside move nothing unless
they have the pad's size and hold its deadman."""
import glob
import math
import os
import re
import xml.etree.ElementTree as ET

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from fastorient.ros import teleop_params
from fastorient.teleop.gaze import GazeConfig
from fastorient.teleop.joystick import LAYOUT_FIELDS, JoystickConfig, JoystickMapper
from fastorient.teleop.keyboard import PAD

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
PADS = {os.path.basename(p)[:-5]: p for p in sorted(glob.glob(os.path.join(ROOT, "config", "pads", "*.yaml")))}
COMMON = os.path.join(ROOT, "config", "teleop_joy.yaml")
LAUNCH = os.path.join(ROOT, "launch_xml", "teleop_joy.launch")


def load(path):
    with open(path) as f:
        return yaml.safe_load(f)


def pad_config(name):
    """JoystickConfig as teleop_node reads it from teleop_joy.yaml + pads/<name>.yaml."""
    params = {"~" + k: v for k, v in {**load(COMMON), **load(PADS[name])}.items()}
    return teleop_params.joystick_config(lambda n, d: params.get(n, d))


def test_the_pads_are_there():
    assert set(PADS) == {"xbox", "ps4", "ps3", "f710", "keyboard"}


@pytest.mark.parametrize("name", sorted(PADS))
def test_a_pad_file_holds_only_its_whole_layout(name):
    assert set(load(PADS[name])) == set(LAYOUT_FIELDS)


def test_the_common_file_holds_no_layout_and_only_real_parameters():
    common = load(COMMON)
    assert not set(common) & set(LAYOUT_FIELDS)
    known = (set(JoystickConfig.__dataclass_fields__) | set(teleop_params.PARAMS)
             | set(teleop_params.GAZE_PARAMS.values()))
    assert set(common) <= known, set(common) - known
    # Every common joystick setting is shown there (the layout comes from the pad files).
    assert set(JoystickConfig.__dataclass_fields__) - set(LAYOUT_FIELDS) <= set(common)
    assert {"gaze_" + f for f in GazeConfig.__dataclass_fields__} <= set(common)


def test_the_common_file_shows_the_codes_defaults_for_the_safety_settings():
    common, defaults = load(COMMON), JoystickConfig()
    for key in ("timeout", "deadzone", "max_speed", "scale_wrist", "require_enable_button"):
        assert common[key] == getattr(defaults, key), key
    assert common["check_rate"] == teleop_params.PARAMS["check_rate"].default
    assert common["grasp_view_timeout"] == teleop_params.PARAMS["grasp_view_timeout"].default
    # The safety bound of issue 10: a silent pad stops within 0.2 s.
    assert common["timeout"] + 1.0 / common["check_rate"] < 0.2


@pytest.mark.parametrize("name", sorted(PADS))
def test_every_pad_loads_into_a_valid_config(name):
    cfg = pad_config(name)
    assert cfg.axes_count > 0 and cfg.buttons_count > 0
    assert cfg.enable_button >= 0 and cfg.grasp_button >= 0 and cfg.cancel_button >= 0
    assert cfg.auto_wrist_button >= 0 and cfg.wrist_ccw_button >= 0 and cfg.wrist_cw_button >= 0


@pytest.mark.parametrize("name", sorted(PADS))
def test_every_pad_file_names_its_buttons_in_comments(name):
    lines = [line for line in open(PADS[name]) if re.match(r"^\w+_button:", line)]
    assert lines and all("#" in line for line in lines)


def test_the_codes_defaults_are_the_xbox_pad():
    xbox, defaults = load(PADS["xbox"]), JoystickConfig()
    assert {k: getattr(defaults, k) for k in LAYOUT_FIELDS} == xbox


def test_the_keyboard_pad_is_keyboard_teleops():
    assert load(PADS["keyboard"]) == PAD


def test_the_launch_offers_the_pads_and_defaults_to_xbox():
    args = {a.get("name"): a for a in ET.parse(LAUNCH).getroot().iter("arg")}
    assert args["joy_config"].get("default") == "xbox"
    for name in PADS:
        assert name in args["joy_config"].get("doc")
    for name in ("orientation", "auto_wrist_enable", "auto_wrist", "joy_respawn", "teleop_respawn",
                 "ns", "device", "camera_twist", "grasp_action"):
        assert name in args, name
    assert args["orientation"].get("default") == "/fastorient/orientation"
    assert args["auto_wrist_enable"].get("default") == "/auto_wrist/enable"
    assert args["auto_wrist"].get("default") == "true"


AXIS_VALUES = st.one_of(st.floats(-1.0, 1.0), st.floats(allow_nan=True, allow_infinity=True))
BUTTON_VALUES = st.one_of(st.integers(0, 1), st.integers(-2, 3))


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(sorted(PADS)), st.data())
def test_no_pad_moves_on_a_message_that_does_not_fit(name, data):
    cfg = pad_config(name)
    # Lengths near the pad's (off by a few, or the other pads' sizes), any values.
    sizes = sorted({(pad_config(n).axes_count, pad_config(n).buttons_count) for n in PADS})
    n_axes, n_buttons = data.draw(st.one_of(
        st.sampled_from(sizes),
        st.tuples(st.integers(0, cfg.axes_count + 3), st.integers(0, cfg.buttons_count + 3))))
    axes_in = data.draw(st.lists(AXIS_VALUES, min_size=n_axes, max_size=n_axes))
    buttons_in = data.draw(st.lists(BUTTON_VALUES, min_size=n_buttons, max_size=n_buttons))
    m = JoystickMapper(cfg)
    m.update([0.0] * cfg.axes_count, [0] * cfg.buttons_count, 0.0)     # a released pad first
    cmd = m.update(axes_in, buttons_in, 0.05)
    fits = (n_axes, n_buttons) == (cfg.axes_count, cfg.buttons_count)
    sane = all(math.isfinite(a) for a in axes_in) and all(b in (0, 1) for b in buttons_in)
    deadman = any(0 <= b < n_buttons and buttons_in[b] == 1 for b in (cfg.enable_button, cfg.enable_turbo_button))
    if cmd.moving or cmd.enabled:
        assert fits and sane and deadman, (name, axes_in, buttons_in, cmd)
    if cmd.grasp or cmd.cancel or cmd.toggle_auto_wrist:
        assert fits and sane
    if not (fits and sane):
        assert cmd.problem


def test_teleop_nodes_own_parameters_are_checked():
    common = {"~" + k: v for k, v in load(COMMON).items()}
    cfg = teleop_params.node_params(lambda n, d: common.get(n, d))
    assert cfg["check_rate"] >= cfg["publish_rate"] and cfg["auto_wrist"] is True
    with pytest.raises(ValueError, match="~check_rate"):
        teleop_params.node_params(lambda n, d: 10.0 if n == "~check_rate" else d)
    with pytest.raises(ValueError, match="~grasp_view_timeout"):
        teleop_params.node_params(lambda n, d: 0.0 if n == "~grasp_view_timeout" else d)
    with pytest.raises(ValueError, match="~auto_wrist"):
        teleop_params.node_params(lambda n, d: "yes" if n == "~auto_wrist" else d)
