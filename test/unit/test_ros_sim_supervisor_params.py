"""ROS parameters -> SupervisorConfig (fastorient.ros.supervisor_params), no master."""
import math

import pytest

from fastorient.control.supervisor import Stage, SupervisorConfig
from fastorient.ros.supervisor_params import config_from, defaults, describe, scalar_fields


def test_defaults_give_the_library_defaults():
    cfg = config_from({})
    lib = SupervisorConfig()
    for name in scalar_fields():
        assert getattr(cfg, name) == getattr(lib, name)
    assert cfg.timeouts == lib.timeouts
    assert len(cfg.joint_lower) == 6 and all(lo < hi for lo, hi in zip(cfg.joint_lower, cfg.joint_upper))


def test_values_are_applied():
    cfg = config_from({"servo_gain": 2, "lost_frames": 3, "timeout_servo": 4.5,
                       "joint_lower": [-1] * 6, "joint_upper": [1] * 6})
    assert cfg.servo_gain == 2.0 and isinstance(cfg.servo_gain, float)
    assert cfg.lost_frames == 3 and isinstance(cfg.lost_frames, int)
    assert cfg.timeouts[Stage.SERVO] == 4.5
    assert cfg.timeouts[Stage.ORIENT] == SupervisorConfig().timeouts[Stage.ORIENT]
    assert cfg.joint_lower == (-1.0,) * 6
    assert "timeout_servo=4.5" in describe(cfg)


@pytest.mark.parametrize("values, words", [
    ({"servo_gian": 1.0}, "unknown"),
    ({"servo_gain": "fast"}, "number"),
    ({"servo_gain": math.nan}, "finite"),
    ({"lost_frames": 2.5}, "integer"),
    ({"lost_frames": True}, "number"),
    ({"n_frames": 0}, "n_frames"),
    ({"timeout_orient": 0.0}, "positive"),
    ({"timeout_reach": 1.0}, "unknown"),
    ({"joint_lower": [0.0] * 5}, "six"),
    ({"joint_lower": [2.0] * 6, "joint_upper": [1.0] * 6}, "increasing"),
])
def test_bad_values_name_the_parameter(values, words):
    with pytest.raises(ValueError, match=words):
        config_from(values)


def test_every_default_is_a_parameter():
    d = defaults()
    assert {"servo_gain", "lost_frames", "timeout_verify", "joint_lower"} <= set(d)
