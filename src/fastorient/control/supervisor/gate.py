"""What stands between the grasp supervisor's decisions and the robot: a goal's checks and its gate.

:func:`goal_timeout` turns a goal's ``timeout`` field into seconds or refuses it with a reason
(NaN, infinities, negative or absurd values are never silently replaced by the default).

:class:`MotionGate` serialises motion with the events that must stop it. The goal loop sends
every actuation through :meth:`MotionGate.send`; a cancel, a new goal or a shutdown calls
:meth:`MotionGate.close` from another thread (actionlib's, rospy's signal handler). Both hold one
lock, so once ``close`` has returned no motion can be sent any more -- not even the one the loop
was computing while the cancel arrived -- until the next goal :meth:`opens <MotionGate.open>`
the gate. ``close`` sends the stop itself, so the zero twist does not wait for the loop's next
tick. ROS-free (the senders are callables), unit-tested without a master.
"""
from __future__ import annotations

import math
import threading
from typing import Callable, Optional

#: The longest goal timeout accepted (s): longer is a mistake, not a grasp.
MAX_GOAL_TIMEOUT = 3600.0


def goal_timeout(value, default: float) -> float:
    """The whole-grasp limit for a goal's ``timeout`` field.

    Args:
        value: the goal's field: 0 means ``default``.
        default: the supervisor's ``~timeout`` (s).

    Returns:
        Seconds, in (0, MAX_GOAL_TIMEOUT].

    Raises:
        ValueError: NaN, an infinity, a negative number, more than MAX_GOAL_TIMEOUT, or not a
            number; the message names the field and its value.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"bad goal: timeout must be a number, got {value!r}")
    value = float(value)
    if value == 0.0:
        return float(default)
    if not math.isfinite(value) or value < 0.0 or value > MAX_GOAL_TIMEOUT:
        raise ValueError(f"bad goal: timeout = {value!r} s; expected 0 (the supervisor's ~timeout, "
                         f"{default:g} s) or a finite number of seconds in (0, {MAX_GOAL_TIMEOUT:g}]")
    return value


class MotionGate:
    """Motion passes while the gate is open; closing it stops the robot and keeps it stopped.

    Args:
        stop: called (under the gate's lock) to stop the robot: zero twist, wrist target
            cancelled. It must not block for long.
    """

    def __init__(self, stop: Callable[[], None]):
        self._stop = stop
        self._lock = threading.Lock()
        self._reason: Optional[str] = "no goal"

    @property
    def closed_reason(self) -> Optional[str]:
        """Why the gate is closed, or None while it is open."""
        return self._reason

    def open(self) -> None:
        """Let motion through (a new goal starts)."""
        with self._lock:
            self._reason = None

    def close(self, reason: str) -> bool:
        """Stop the robot now and refuse motion until :meth:`open`.

        Returns:
            True if this call closed the gate (False: it was closed already; the robot is
            stopped again all the same).
        """
        with self._lock:
            first = self._reason is None
            if first:
                self._reason = reason or "stopped"
            self._stop()
            return first

    def send(self, moving: bool, send: Callable[[], None]) -> bool:
        """Run ``send`` unless it is motion and the gate is closed.

        Args:
            moving: whether ``send`` would move the robot (a nonzero twist, a wrist target, a
                gripper goal); a stop always goes through.
            send: publishes the actuation.

        Returns:
            True if ``send`` ran.
        """
        with self._lock:
            if moving and self._reason is not None:
                return False
            send()
            return True


__all__ = ["MAX_GOAL_TIMEOUT", "MotionGate", "goal_timeout"]
