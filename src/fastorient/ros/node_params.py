"""One way for the nodes to read their private parameters: defaults, checks, one start-up log line.

A node declares its parameters once, as ``{name: Param(default, kind, check, doc)}``, and calls
:func:`read_params`; what comes back is a plain dict of checked values. A missing parameter takes
its default; a value of the wrong type or outside its range raises ValueError naming ``~name``
(the node logs it as fatal, or, at run time, keeps its old value). No rospy at import time: the
getter is passed in, so the checks are unit-tested without a master.

Example::

    PARAMS = {"rate": Param(50.0, float, positive, "[Hz] command rate"),
              "frame": Param("base_link", str, doc="the base frame")}
    cfg = read_params(PARAMS, rospy.get_param, "arm_bridge_node", rospy.loginfo)
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Optional


@dataclass(frozen=True)
class Param:
    """One private parameter.

    Attributes:
        default: its value when not set (None = optional, stays None when not set).
        kind: float, int, bool, str, list or dict (ints are accepted for floats; for lists the
            items are not converted: give ``check`` to validate them).
        check: ``f(value) -> None`` raising ValueError with a reason (e.g. :func:`positive`).
        doc: one line for the documentation and the YAML files.
    """

    default: Any
    kind: type = float
    check: Optional[Callable[[Any], None]] = None
    doc: str = ""


def positive(value) -> None:
    """A finite number > 0."""
    if not (math.isfinite(value) and value > 0):
        raise ValueError("must be a finite number > 0")


def non_negative(value) -> None:
    """A finite number >= 0."""
    if not (math.isfinite(value) and value >= 0):
        raise ValueError("must be a finite number >= 0")


def finite(value) -> None:
    """A finite number."""
    if not math.isfinite(value):
        raise ValueError("must be a finite number")


def at_least_one(value) -> None:
    """An integer >= 1."""
    if value < 1:
        raise ValueError("must be >= 1")


def one_of(*choices) -> Callable[[Any], None]:
    """A check: one of ``choices``."""
    def check(value):
        if value not in choices:
            raise ValueError(f"must be one of {', '.join(map(str, choices))}")
    return check


def numbers(n: int) -> Callable[[Any], None]:
    """A check: a list of ``n`` finite numbers."""
    def check(value):
        if len(value) != n or not all(_is_number(v) and math.isfinite(v) for v in value):
            raise ValueError(f"must be a list of {n} finite numbers")
    return check


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def convert(name: str, spec: Param, value):
    """``value`` as ``spec.kind``, checked; ValueError naming ``~name`` otherwise."""
    if value is None:
        if spec.default is None:
            return None
        raise ValueError(f"~{name} must be set")
    kind = spec.kind
    try:
        if kind is float:
            if not _is_number(value):
                raise ValueError(f"must be a number, got {value!r}")
            value = float(value)
        elif kind is int:
            if not _is_number(value) or float(value) != int(value):
                raise ValueError(f"must be an integer, got {value!r}")
            value = int(value)
        elif kind is bool:
            if not isinstance(value, bool):
                raise ValueError(f"must be true or false, got {value!r}")
        elif kind is str:
            value = str(value)
        elif kind is list:
            if not isinstance(value, (list, tuple)):
                raise ValueError(f"must be a list, got {value!r}")
            value = list(value)
        elif kind is dict:
            if not isinstance(value, dict):
                raise ValueError(f"must be a dict, got {value!r}")
        if spec.check is not None:
            spec.check(value)
    except ValueError as err:
        text = str(err)
        raise ValueError(f"~{name} {text}" + ("" if "got" in text else f", got {value!r}")) from None
    return value


def read_params(specs: dict, get_param: Callable[[str, Any], Any], node: str = "",
                log: Optional[Callable[[str], None]] = None) -> dict:
    """Every parameter of ``specs`` read with ``get_param("~name", default)``, converted, checked.

    Logs one line ``node: name=value, ...`` with ``log`` when given.

    Raises:
        ValueError: the first bad value, naming its parameter.
    """
    values = {}
    for name, spec in specs.items():
        values[name] = convert(name, spec, get_param("~" + name, spec.default))
    if log is not None:
        log(f"{node}: " + ", ".join(f"{k}={v!r}" for k, v in values.items()))
    return values


__all__ = ["Param", "read_params", "convert", "positive", "non_negative", "finite", "at_least_one",
           "numbers", "one_of"]
