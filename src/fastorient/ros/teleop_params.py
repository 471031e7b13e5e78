"""teleop_node's private parameters: the node's own, the joystick mapping's and the gaze's.

The joystick mapping takes teleop_twist_joy's names (``~axis_linear/x``, ``~enable_button``, ...,
one per :class:`~fastorient.teleop.joystick.JoystickConfig` field, defaults from there); a pad file
(config/pads/*.yaml) sets its layout fields, config/teleop_joy.yaml the common ones. The gaze
takes ``~gaze_<field>`` for each :class:`~fastorient.teleop.gaze.GazeConfig` field.
"""
import dataclasses
from collections.abc import Mapping

from fastorient.ros.node_params import Param, convert, non_negative, one_of, positive, read_params
from fastorient.teleop.gaze import GazeConfig
from fastorient.teleop.joystick import JoystickConfig

GAZE_PARAMS = {f.name: "gaze_" + f.name for f in dataclasses.fields(GazeConfig)}
JOY_PARAMS = {f.name: f.name for f in dataclasses.fields(JoystickConfig)}

#: teleop_node's own parameters (the joystick's and the gaze's come from their configs).
PARAMS = {
    "publish_rate": Param(20.0, float, positive, "[Hz] camera_twist repeats while moving"),
    "check_rate": Param(50.0, float, positive, "[Hz] staleness checks: a silent pad stops within "
                        "timeout + 1/check_rate"),
    "frame_id": Param("", str, doc="frame_id of camera_twist ('' = the camera frame)"),
    "grasp_action": Param("grasp", str, doc="the grasp supervisor's action"),
    "grasp_timeout": Param(0.0, float, non_negative, "[s] the goal's timeout; 0 = the supervisor's"),
    "grasp_view_timeout": Param(0.5, float, positive, "[s] the grasp button needs a found "
                                "orientation received at most this long ago"),
    "auto_wrist": Param(True, bool, doc="automatic wrist control at start (auto_wrist/enable)"),
    "use_gaze": Param(False, bool, doc="also steer by gaze (dwell = grasp)"),
    "gaze_units": Param("normalized", str, one_of("normalized", "pixels"), "normalized or pixels"),
}


def _config_from(cls, names, get):
    """A ``cls`` dataclass from ``~<names[field]>`` parameters, each checked by node_params."""
    d = cls()
    values = {}
    for f in dataclasses.fields(cls):
        default = getattr(d, f.name)
        kind = dict if isinstance(default, Mapping) else type(default)
        value = convert(names[f.name], Param(dict(default) if kind is dict else default, kind),
                        get("~" + names[f.name], dict(default) if kind is dict else default))
        if kind is dict:
            cast = type(next(iter(default.values())))
            try:
                value = {str(k): cast(v) for k, v in value.items()}
            except (TypeError, ValueError):
                raise ValueError(f"~{names[f.name]} must map x, y, z to numbers, got {value!r}") from None
        values[f.name] = value
    return cls(**values)


def joystick_config(get):
    """JoystickConfig from the private parameters (teleop_twist_joy's names)."""
    return _config_from(JoystickConfig, JOY_PARAMS, get)


def gaze_config(get):
    """GazeConfig from the ``~gaze_*`` private parameters."""
    return _config_from(GazeConfig, GAZE_PARAMS, get)


def node_params(get):
    """The node's own parameters, checked (check_rate must not be below publish_rate)."""
    cfg = read_params(PARAMS, get)
    if cfg["check_rate"] < cfg["publish_rate"]:
        raise ValueError(f"~check_rate ({cfg['check_rate']:g} Hz) must be >= ~publish_rate "
                         f"({cfg['publish_rate']:g} Hz)")
    return cfg
