"""config/auto_wrist.yaml lists every auto_wrist_node parameter with the code's default; the
node's limits come from the URDF less the bridge's margin."""
import math
import os
import re

import pytest
import yaml

pytest.importorskip("rospy")
pytest.importorskip("fastorient.msg", reason="messages not built or devel space not sourced (make test does both)")

from fastorient.control.arm_bridge import BridgeConfig  # noqa: E402
from fastorient.ros import auto_wrist_node  # noqa: E402
from fastorient.ros.arm_bridge_node import package_urdf  # noqa: E402

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
ENTRY = re.compile(r"^(?:# )?(\w+): ([^#\s][^#]*?)\s*(?:#.*)?$")


def entries():
    out = {}
    for line in open(os.path.join(ROOT, "config", "auto_wrist.yaml")):
        m = ENTRY.match(line.rstrip("\n"))
        if m:
            out[m.group(1)] = yaml.safe_load(m.group(2))
    return out


def test_every_parameter_listed_with_its_default():
    listed = entries()
    assert set(listed) == set(auto_wrist_node.PARAMS), \
        f"missing {set(auto_wrist_node.PARAMS) - set(listed)}, unknown {set(listed) - set(auto_wrist_node.PARAMS)}"
    for key, value in listed.items():
        default = auto_wrist_node.PARAMS[key].default
        if isinstance(default, float) and math.isnan(default):
            continue   # surface_z: NaN = off; the file shows an example value, commented out
        if isinstance(default, float):
            assert value == pytest.approx(default, rel=2e-3), f"{key}: {value} vs {default}"
        else:
            assert value == default, f"{key}: {value!r} vs {default!r}"


def test_wrist_limits_from_the_urdf_less_the_bridge_margin():
    limits = auto_wrist_node.wrist_limits(str(package_urdf()), "base_link", "wrist_camera_optical_frame",
                                          "wrist_3_joint")
    margin = BridgeConfig().joint_margin
    assert limits.lower == pytest.approx(-2 * math.pi + margin)
    assert limits.upper == pytest.approx(2 * math.pi - margin)
    with pytest.raises(ValueError, match="not the last joint"):
        auto_wrist_node.wrist_limits(str(package_urdf()), "base_link", "wrist_camera_optical_frame", "elbow_joint")
