"""fastorient.ros.node_params: the nodes' one parameter reader (no master)."""
import math

import pytest
from hypothesis import given, strategies as st

from fastorient.ros.node_params import Param, at_least_one, convert, numbers, positive, read_params

SPECS = {"rate": Param(50.0, float, positive, "[Hz]"), "n": Param(3, int, at_least_one),
         "on": Param(False, bool), "frame": Param("base_link", str), "box": Param([0.0, 1.0], list, numbers(2)),
         "opt": Param(None, float, positive)}


def test_defaults_are_read_converted_and_logged():
    lines = []
    got = read_params(SPECS, lambda name, default: default, "node", lines.append)
    assert got == {"rate": 50.0, "n": 3, "on": False, "frame": "base_link", "box": [0.0, 1.0], "opt": None}
    assert lines == ["node: rate=50.0, n=3, on=False, frame='base_link', box=[0.0, 1.0], opt=None"]


def test_given_values_win_and_ints_are_floats():
    given_values = {"~rate": 100, "~opt": 2}
    got = read_params(SPECS, lambda name, default: given_values.get(name, default))
    assert got["rate"] == 100.0 and isinstance(got["rate"], float) and got["opt"] == 2.0


@pytest.mark.parametrize("name, value, words", [
    ("rate", -1.0, "> 0"), ("rate", "fast", "number"), ("rate", math.inf, "> 0"), ("rate", True, "number"),
    ("n", 2.5, "integer"), ("n", 0, ">= 1"), ("on", "yes", "true or false"), ("box", [1.0], "2 finite"),
    ("box", "x", "list")])
def test_bad_values_name_the_parameter(name, value, words):
    with pytest.raises(ValueError, match=rf"~{name} .*{words}"):
        convert(name, SPECS[name], value)


@given(st.floats(allow_nan=True, allow_infinity=True))
def test_a_float_parameter_is_finite_and_positive_or_refused(x):
    try:
        v = convert("rate", SPECS["rate"], x)
    except ValueError as err:
        assert "~rate" in str(err)
        assert not (math.isfinite(x) and x > 0)
    else:
        assert math.isfinite(v) and v > 0 and v == x


def test_teleop_configs_come_from_node_params():
    pytest.importorskip("rospy")
    from fastorient.ros import teleop_node
    from fastorient.teleop.gaze import GazeConfig
    from fastorient.teleop.joystick import JoystickConfig

    names = {f: f for f in teleop_node.JoystickConfig.__dataclass_fields__}
    assert teleop_node._config_from(JoystickConfig, names, lambda n, d: d) == JoystickConfig()
    given = {"~scale_linear": {"x": 1, "y": -0.2, "z": 0.3}, "~enable_button": 7}
    cfg = teleop_node._config_from(JoystickConfig, names, lambda n, d: given.get(n, d))
    assert cfg.scale_linear == {"x": 1.0, "y": -0.2, "z": 0.3} and cfg.enable_button == 7
    with pytest.raises(ValueError, match="~enable_button"):
        teleop_node._config_from(JoystickConfig, names, lambda n, d: 2.5 if n == "~enable_button" else d)
    with pytest.raises(ValueError, match="~gaze_dwell_time"):
        teleop_node._config_from(GazeConfig, teleop_node.GAZE_PARAMS,
                                 lambda n, d: "long" if n == "~gaze_dwell_time" else d)
