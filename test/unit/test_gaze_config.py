"""config/gaze.yaml names only real parameters with the code's defaults, lists all of them, and
its surface corners are the simulated table's markers' surface."""
import os
import re

import numpy as np
import pytest
import yaml

pytest.importorskip("rospy")
pytest.importorskip("fastorient.msg", reason="messages not built or devel space not sourced (make test does both)")

from fastorient.ros import gaze_node, gaze_teleop_node  # noqa: E402
from fastorient.sim.gaze_scene import GazeLayout  # noqa: E402

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config", "gaze.yaml")
ENTRY = re.compile(r"^  (?:# )?(\w+): ([^#\s][^#]*?)\s*(?:#.*)?$")
PARAMS = {"gaze_node": gaze_node.PARAMS,
          "gaze_teleop_node": {**gaze_teleop_node.PARAMS, **gaze_teleop_node.REACH_PARAMS}}


def _entries():
    section, out = None, []
    for line in open(CONFIG):
        if re.match(r"^\w+:\s*$", line):
            section = line.split(":")[0]
        m = ENTRY.match(line.rstrip("\n"))
        if m and section:
            out.append((section, m.group(1), yaml.safe_load(m.group(2))))
    return out


def test_every_entry_is_a_parameter_with_its_default():
    entries = _entries()
    for section, key, value in entries:
        assert key in PARAMS[section], f"config/gaze.yaml: {section}/{key} is not a parameter"
        if key == "surface_corners":
            continue
        default = PARAMS[section][key].default
        assert value == pytest.approx(default) if isinstance(default, float) else value == default, \
            f"config/gaze.yaml: {section}/{key} shows {value!r}, the code's default is {default!r}"
    for section, params in PARAMS.items():
        listed = {key for s, key, _ in entries if s == section}
        assert listed == set(params), f"config/gaze.yaml misses {section}: {set(params) - listed}"


def test_the_surface_corners_are_the_simulated_tables():
    data = yaml.safe_load(open(CONFIG))
    corners = np.array(data["gaze_node"]["surface_corners"], float)
    assert corners == pytest.approx(GazeLayout().surface_corners())


def test_the_surface_name_is_the_stand_ins():
    from fastorient.ros import sim_node
    assert sim_node.PARAMS["gaze_user_surface"].default == gaze_node.PARAMS["surface_name"].default
    assert sim_node.PARAMS["gaze_user_port"].default == 50020
    assert gaze_node.PARAMS["pupil_remote"].default.endswith(":50020")


def test_the_gaze_users_intents():
    from fastorient.ros.sim_gaze_user import parse_intent
    assert parse_intent("object 1") == ("object", 1)
    assert parse_intent("table 0.9 -0.1") == ("table", 0.9, -0.1)
    assert parse_intent("away") == ("away",) and parse_intent("double_blink") == ("double_blink",)
    for bad in ("object", "object one", "table 1", "look left", ""):
        with pytest.raises(ValueError, match="intent"):
            parse_intent(bad)


def test_the_teleop_nodes_reach_parameters_make_a_config():
    from fastorient.gaze.reach import ReachConfig
    config = ReachConfig(**{k: p.default for k, p in gaze_teleop_node.REACH_PARAMS.items()})
    assert config == ReachConfig()
    with pytest.raises(ValueError, match="dwell, double_blink, button"):
        gaze_teleop_node.REACH_PARAMS["confirm"].check("wink")
