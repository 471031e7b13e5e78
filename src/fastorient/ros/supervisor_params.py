"""ROS parameters <-> the grasp supervisor's SupervisorConfig, checked; no rospy here.

Every scalar field of :class:`fastorient.control.supervisor.SupervisorConfig` is a private
parameter of the grasp_supervisor node with the same name (``~servo_gain``, ``~lost_frames``, ...);
the stage timeouts are ``~timeout_reach`` ... ``~timeout_verify``; the arm's joint limits default
to the UR10's (fastorient.sim.urdf_model) and can be given as ``~joint_lower`` / ``~joint_upper``
lists of six radians. Unknown or malformed values raise ValueError naming the parameter.
Every :class:`~fastorient.control.motion_executor.MotionConfig` field is ``~motion_<name>``
(:func:`motion_config_from`). :func:`result_message` fills a fastorient/GraspResult from the
supervisor's result.
"""
from __future__ import annotations

import dataclasses
import math

from fastorient.control.motion_executor import MotionConfig
from fastorient.control.supervisor import Stage, SupervisorConfig, WORK_STAGES
from fastorient.ros.node_params import Param, convert

_SKIP = ("timeouts", "joint_lower", "joint_upper")
MOTION_PREFIX = "motion_"


def scalar_fields():
    """{name: default} of SupervisorConfig's fields but the timeouts and joint limits."""
    cfg = SupervisorConfig()
    return {f.name: getattr(cfg, f.name) for f in dataclasses.fields(SupervisorConfig) if f.name not in _SKIP}


def timeout_names():
    """{parameter name: Stage} of the stage timeouts."""
    return {f"timeout_{s.value.lower()}": s for s in WORK_STAGES}


def defaults():
    """Every parameter with its default (joint limits from the simulated UR10)."""
    from fastorient.sim.urdf_model import ARM_JOINTS, JOINT_LIMITS

    values = dict(scalar_fields())
    cfg = SupervisorConfig()
    for name, stage in timeout_names().items():
        values[name] = cfg.timeouts[stage]
    values["joint_lower"] = [JOINT_LIMITS[j][0] for j in ARM_JOINTS]
    values["joint_upper"] = [JOINT_LIMITS[j][1] for j in ARM_JOINTS]
    return values


def _number(name, value, kind):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"~{name} must be a number, got {value!r}")
    if kind is int:
        if float(value) != int(value):
            raise ValueError(f"~{name} must be an integer, got {value!r}")
        value = int(value)
    value = kind(value)
    if not math.isfinite(value) or value < 0:
        raise ValueError(f"~{name} must be a finite number >= 0, got {value!r}")
    return value


def _value(name, value, default):
    """``value`` checked against the type of the field's ``default``."""
    if default is None:  # an optional number
        return None if value is None or value == "" else _number(name, value, float)
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f"~{name} must be true or false, got {value!r}")
        return value
    if isinstance(default, str):
        return str(value)
    if isinstance(default, (tuple, list)):
        if not isinstance(value, (tuple, list)) or len(value) != len(default):
            raise ValueError(f"~{name} must be a list of {len(default)} numbers, got {value!r}")
        out = []
        for v in value:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"~{name} must be a list of {len(default)} finite numbers, got {value!r}")
            out.append(float(v))
        return tuple(out)
    return _number(name, value, type(default))


def config_from(values):
    """A SupervisorConfig from a {parameter: value} dict (missing keys keep their defaults).

    Raises:
        ValueError: an unknown parameter, a wrong type, a negative or non-finite number, or
            joint limits that are not six increasing pairs.
    """
    base = defaults()
    unknown = sorted(set(values) - set(base))
    if unknown:
        raise ValueError(f"unknown supervisor parameter(s) {unknown}")
    merged = {**base, **values}
    kwargs = {}
    for name, default in scalar_fields().items():
        kwargs[name] = _value(name, merged[name], default)
    timeouts = {}
    for name, stage in timeout_names().items():
        t = _number(name, merged[name], float)
        if t <= 0:
            raise ValueError(f"~{name} must be positive, got {t}")
        timeouts[stage] = t
    lower, upper = merged["joint_lower"], merged["joint_upper"]
    try:
        lower, upper = [float(x) for x in lower], [float(x) for x in upper]
    except (TypeError, ValueError):
        raise ValueError(f"~joint_lower and ~joint_upper must be lists of numbers, got {lower!r}, {upper!r}")
    if len(lower) != 6 or len(upper) != 6 or not all(lo < hi for lo, hi in zip(lower, upper)):
        raise ValueError(f"~joint_lower / ~joint_upper must be six increasing pairs, got {lower}, {upper}")
    if kwargs["n_frames"] < 1:
        raise ValueError(f"~n_frames must be >= 1, got {kwargs['n_frames']}")
    return SupervisorConfig(**kwargs, timeouts=timeouts, joint_lower=tuple(lower), joint_upper=tuple(upper))


def describe(config):
    """One line with every value, for the start-up log."""
    parts = [f"{k}={getattr(config, k)!r}" for k in scalar_fields()]
    parts += [f"timeout_{s.value.lower()}={config.timeouts[s]!r}" for s in WORK_STAGES]
    return ", ".join(parts)


def motion_config_from(get):
    """MotionConfig from ``~motion_<field>`` parameters (``get(name, default)``).

    Raises:
        ValueError: a value that is not a number (the message names the parameter).
    """
    base = MotionConfig()
    values = {}
    for f in dataclasses.fields(MotionConfig):
        default = getattr(base, f.name)
        values[f.name] = convert(MOTION_PREFIX + f.name, Param(default, float),
                                 get("~" + MOTION_PREFIX + f.name, default))
    return MotionConfig(**values)


def _finite(x):
    x = float(x)
    return x if math.isfinite(x) else float("nan")


def result_message(res, reason_override, out):
    """Fill ``out`` (a fastorient/GraspResult) from the supervisor's GraspResult ``res``; return it.

    ``reason_override`` (if not None) is the message instead of the supervisor's reason.
    """
    out.success = bool(res.success)
    out.stage = res.failed_stage.value if res.failed_stage is not None else Stage.VERIFY.value
    out.message = reason_override or res.reason or "lifted and held"
    out.estimated_object_angle = _finite(res.object_angle)
    out.gripper_angle = _finite(res.gripper_angle)
    out.wrist_rotation = _finite(res.wrist_rotation)
    out.is_round = bool(res.is_round)
    out.servo_iterations = int(res.servo_iterations)
    out.servo_converged = bool(res.servo_converged)
    out.lift_height = _finite(res.lift_height)
    out.stage_names = list(res.stage_times)
    out.stage_durations = [float(v) for v in res.stage_times.values()]
    return out


__all__ = ["config_from", "defaults", "describe", "motion_config_from", "result_message", "scalar_fields",
           "timeout_names", "Stage", "MOTION_PREFIX"]
