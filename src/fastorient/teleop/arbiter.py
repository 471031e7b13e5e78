"""Who moves the camera: the user's inputs or the grasp supervisor (no ROS).

The teleoperation node feeds every input (joystick or keyboard as a
:class:`~fastorient.teleop.joystick.JoyCommand`, gaze as a
:class:`~fastorient.teleop.gaze.GazeCommand`) through :meth:`TeleopArbiter.step` and does what
the returned :class:`Decision` says. The rules:

- a grasp request (grasp button press, gaze dwell) while no grasp runs starts one -- but only
  with an object in view (``grasp_blocked`` empty; :class:`GraspView` decides): otherwise it is
  refused (``Decision.refused`` says why) and nothing is published for that input;
- when a grasp starts the user's motion is stopped first (one zero twist) and the supervisor owns
  the arm until the grasp ends: no user motion is forwarded -- not even zeros, which would fight
  the servo's twists;
- during a grasp only the cancel button does anything;
- after a grasp ends the joystick must release its deadman once before it moves the camera
  again (a pad left with the deadman and stick held must not jerk the arm off the object) and
  the gaze dwell starts over;
- the joystick/keyboard with its deadman held has priority over gaze; gaze moves the camera
  only when it is valid and off-centre;
- motion is published while an input is active; when it stops (deadman released, stale,
  invalid gaze) exactly one zero twist follows, as teleop_twist_joy does, and then nothing --
  so another publisher on the same topic is not drowned in zeros;
- automatic wrist control: the auto-wrist button's press flips :attr:`TeleopArbiter.auto_wrist`
  (``Decision.auto_wrist_changed``; not during a grasp). While it is on, the wrist belongs to
  auto_wrist_node and the user's wrist buttons are dropped (``Decision.wrist_ignored``); while
  it is off, the joystick's ``wrist_rate`` goes out as the twist's rotation about the optical
  axis (``Decision.wrist_rate``). Gaze never turns the wrist.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

from fastorient.teleop.gaze import GazeCommand
from fastorient.teleop.joystick import ZERO, JoyCommand

#: Decision.refused when the newest FastOrient result is missing, old or found nothing.
NOTHING_IN_VIEW = "nothing in view"


@dataclass(frozen=True)
class Decision:
    """What the node should do after one input.

    Attributes:
        twist: camera-frame translation (m/s) to publish now, or None to publish nothing.
        wrist_rate: rad/s about the optical axis to publish with ``twist`` (angular z).
        start_grasp: send a goal to the grasp action.
        cancel_grasp: cancel the running grasp goal.
        refused: why a grasp request was refused ("" = none refused).
        auto_wrist_changed: the auto-wrist toggle was pressed: publish the new state.
        wrist_ignored: the wrist buttons were held while automatic wrist control is on.
        source: "joystick", "gaze", "stop" (the one zero after motion), "grasp", "refused" or "".
    """

    twist: Optional[Tuple[float, float, float]] = None
    wrist_rate: float = 0.0
    start_grasp: bool = False
    cancel_grasp: bool = False
    refused: str = ""
    auto_wrist_changed: bool = False
    wrist_ignored: bool = False
    source: str = ""


class GraspView:
    """Is there an object in view to grasp? FastOrient's results, by receipt time.

    The grasp may start only when the newest result found a target (with finite angles) and
    arrived at most ``timeout`` seconds ago: driving the camera off the object, or FastOrient
    going silent, blocks the grasp button.

    Args:
        timeout: seconds a found result stays good (> 0).
    """

    def __init__(self, timeout: float = 0.5):
        if not (math.isfinite(timeout) and timeout > 0):
            raise ValueError(f"grasp_view_timeout must be > 0 s, got {timeout!r}")
        self.timeout = float(timeout)
        self._t: Optional[float] = None
        self._found = False

    def observe(self, found: bool, gripper_angle: float, t: float) -> None:
        """One result (``found``, its gripper angle in rad) received at time ``t`` (s)."""
        try:
            ok = bool(found) and math.isfinite(float(gripper_angle))
        except (TypeError, ValueError):
            ok = False
        self._t, self._found = t, ok

    def problem(self, t: float) -> str:
        """"" when a grasp may start at time ``t``, else why not (for the log)."""
        if self._t is None:
            return f"{NOTHING_IN_VIEW}: no FastOrient result received yet"
        age = t - self._t
        if not self._found:
            return f"{NOTHING_IN_VIEW}: FastOrient's newest result ({age:.2f} s ago) found no object"
        if age > self.timeout:
            return (f"{NOTHING_IN_VIEW}: FastOrient's newest result is {age:.2f} s old "
                    f"(grasp_view_timeout {self.timeout:g} s)")
        return ""


class TeleopArbiter:
    """The state behind :class:`Decision` (is a grasp running, was motion being published).

    Args:
        auto_wrist: automatic wrist control at start.
    """

    def __init__(self, auto_wrist: bool = True):
        self.grasp_active = False
        self.auto_wrist = bool(auto_wrist)
        self._publishing = False
        self._need_release = False

    def grasp_finished(self) -> None:
        """The grasp goal ended (any outcome) or could not be sent: the user may move again."""
        if self.grasp_active:
            self._need_release = True
        self.grasp_active = False

    def step(self, manual: JoyCommand, gaze: Optional[GazeCommand] = None,
             grasp_blocked: str = "") -> Decision:
        """Combine the newest inputs.

        Args:
            manual: the joystick's (or keyboard's) command; its edges count once.
            gaze: the gaze command, or None when gaze is not used.
            grasp_blocked: why a grasp may not start now ("" = it may), e.g.
                :meth:`GraspView.problem`.
        """
        if self.grasp_active:
            return Decision(cancel_grasp=manual.cancel, source="grasp")
        toggled = bool(manual.toggle_auto_wrist)
        if toggled:
            self.auto_wrist = not self.auto_wrist
        if manual.grasp or (gaze is not None and gaze.grasp):
            if grasp_blocked:
                return Decision(refused=grasp_blocked, auto_wrist_changed=toggled, source="refused")
            self.grasp_active = True
            self._publishing = False
            return Decision(twist=ZERO, start_grasp=True, auto_wrist_changed=toggled, source="grasp")

        if self._need_release and not manual.enabled:
            self._need_release = False
        twist, wrist, ignored, source = None, 0.0, False, ""
        if manual.enabled and not self._need_release:
            twist, source = manual.linear, "joystick"
            if manual.wrist_rate:
                if self.auto_wrist:
                    ignored = True
                else:
                    wrist = float(manual.wrist_rate)
        elif gaze is not None and gaze.valid and gaze.moving:
            twist, source = gaze.linear, "gaze"
        if twist is not None:
            self._publishing = True
            return Decision(twist=tuple(twist), wrist_rate=wrist, wrist_ignored=ignored,
                            auto_wrist_changed=toggled, source=source)
        if self._publishing:
            self._publishing = False
            return Decision(twist=ZERO, auto_wrist_changed=toggled, source="stop")
        return Decision(auto_wrist_changed=toggled)
