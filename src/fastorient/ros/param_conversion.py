"""ROS parameter values <-> fastorient.Params.

ROS parameters and dynamic_reconfigure know ints, doubles, bools and strings; Params also has
tuples (the paper's colour ranges) and an optional float. The mapping, kept in one place so the
start-up parameters, the reconfigure callback and the tests agree:

- a tuple field (``dark_gray_range``, ``paint_colour``, ...) is a YAML list ``[95, 125]`` or a
  string ``"95, 125"`` (dynamic_reconfigure shows it as that string);
- ``work_scale`` (``None`` = the mode's default) is ``0`` on the ROS side;
- every other field has the type of its default; ints given for floats are accepted.

Params itself validates the values and names the field in its ValueError.
"""
import dataclasses

from fastorient import Params

#: Fields whose "None" is written as 0 on the ROS side (0 is not a valid value for them).
NONE_AS_ZERO = ("work_scale",)


def field_names():
    """The names of fastorient.Params' fields, in declaration order."""
    return [f.name for f in dataclasses.fields(Params)]


def _parse_tuple(name, value, length):
    if isinstance(value, str):
        parts = [p for p in value.replace("[", " ").replace("]", " ").replace("(", " ")
                 .replace(")", " ").replace(",", " ").split()]
    elif isinstance(value, (list, tuple)):
        parts = list(value)
    else:
        raise ValueError(f"Params.{name} = {value!r}: expected {length} integers, e.g. "
                         f"'{', '.join(['0'] * length)}'")
    try:
        ints = tuple(int(p) for p in parts)
    except (TypeError, ValueError) as err:
        raise ValueError(f"Params.{name} = {value!r}: expected {length} integers") from err
    if len(ints) != length:
        raise ValueError(f"Params.{name} = {value!r}: expected {length} integers, got {len(ints)}")
    return ints


def _parse_bool(name, value):
    """A switch from the parameter server: a bool, 0 or 1, or true/false/yes/no/on/off (any case;
    a launch file's ``type="str"`` or a string given on the command line)."""
    if isinstance(value, bool):
        return value
    if isinstance(value, (int, float)) and value in (0, 1):
        return bool(value)
    if isinstance(value, str) and value.strip().lower() in _BOOL_WORDS:
        return _BOOL_WORDS[value.strip().lower()]
    raise ValueError(f"Params.{name} = {value!r}: expected true or false")


_BOOL_WORDS = {"true": True, "false": False, "yes": True, "no": False, "on": True, "off": False,
               "1": True, "0": False}


def to_field_value(name, value, default):
    """Convert one ROS-side value to the type Params expects for ``name``.

    Args:
        name: the Params field.
        value: what the parameter server or dynamic_reconfigure holds.
        default: the field's current (or default) value, which gives its type.

    Returns:
        The value for Params(**{name: ...}).

    Raises:
        ValueError: the value cannot be read as that type.
    """
    if name in NONE_AS_ZERO:
        if value is None or value == 0:
            return None
        return float(value)
    if isinstance(default, tuple):
        return _parse_tuple(name, value, len(default))
    if isinstance(default, bool):
        return _parse_bool(name, value)
    if isinstance(default, float) and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if isinstance(default, int) and isinstance(value, float) and value.is_integer():
        return int(value)
    return value


def to_ros_value(name, value):
    """The ROS-side form of a Params value (for the parameter server and dynamic_reconfigure)."""
    if name in NONE_AS_ZERO:
        return 0.0 if value is None else float(value)
    if isinstance(value, tuple):
        return ", ".join(str(v) for v in value)
    return value


def params_from(values, base=None):
    """Build Params from a mapping that may hold other keys too (node parameters, groups).

    Args:
        values: mapping name -> ROS-side value.
        base: Params that fills the fields absent from ``values`` (default Params()).

    Returns:
        Params.

    Raises:
        ValueError: a value is malformed or Params rejects it (the message names the field).
    """
    base = base if base is not None else Params()
    kwargs = {}
    for name in field_names():
        current = getattr(base, name)
        default = getattr(Params(), name)
        kwargs[name] = to_field_value(name, values[name], default) if name in values else current
    return Params(**kwargs)
