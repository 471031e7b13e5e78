"""Counting a pad user's inputs from the Joy messages (no ROS): what a benchmark calls user effort.

:class:`InputCounter` takes each Joy message (axes, buttons) a user's pad sends and counts

- **stick onsets**: one of the pad's motion axes (``JoystickConfig.axis_linear``) rising above
  ``onset`` (in magnitude) after having been at or below ``rest`` -- a Schmitt trigger, so the
  tremor of a held stick is not counted again; a diagonal push counts once per axis it moves;
- **button presses**: rising edges (0 -> 1) of any button, by role (:data:`BUTTON_ROLES`: deadman,
  turbo, grasp, cancel, toggle, wrist; any other button is "other").

``total`` = stick onsets + button presses. The same definition applies to a person's Joy log
and to the scripted :class:`~fastorient.teleop.user_model.UserModel`.
"""
from __future__ import annotations

import collections
from typing import Optional, Sequence, Tuple

from fastorient.teleop.joystick import JoystickConfig

#: JoystickConfig button fields and what the counter calls their presses.
BUTTON_ROLES = {"enable_button": "deadman", "enable_turbo_button": "turbo", "grasp_button": "grasp",
                "cancel_button": "cancel", "auto_wrist_button": "toggle", "wrist_ccw_button": "wrist",
                "wrist_cw_button": "wrist"}


class InputCounter:
    """Stick onsets and button presses in a stream of Joy messages (see the module docstring).

    Args:
        pad: the layout (which axes move the camera, which button has which role).
        onset: |axis| above this starts a stick input ...
        rest: ... once it has been at or below this.
    """

    def __init__(self, pad: Optional[JoystickConfig] = None, onset: float = 0.2, rest: float = 0.1):
        if not 0.0 <= rest < onset <= 1.0:
            raise ValueError(f"expected 0 <= rest < onset <= 1, got rest={rest!r} onset={onset!r}")
        self.pad = pad or JoystickConfig()
        self.onset, self.rest = float(onset), float(rest)
        self._axes = sorted(set(self.pad.axis_linear.values()))
        self._roles = {getattr(self.pad, n): r for n, r in BUTTON_ROLES.items() if getattr(self.pad, n) >= 0}
        self._armed = {i: True for i in self._axes}
        self._prev: Tuple[int, ...] = ()
        self.stick_onsets = 0
        self.presses: dict = collections.Counter()

    def add(self, axes: Sequence[float], buttons: Sequence[int]) -> None:
        """Take one Joy message."""
        for i in self._axes:
            a = abs(float(axes[i])) if i < len(axes) else 0.0
            if self._armed[i] and a > self.onset:
                self.stick_onsets += 1
                self._armed[i] = False
            elif a <= self.rest:
                self._armed[i] = True
        for i, b in enumerate(buttons):
            if b and not (i < len(self._prev) and self._prev[i]):
                self.presses[self._roles.get(i, "other")] += 1
        self._prev = tuple(int(b) for b in buttons)

    @property
    def button_presses(self) -> int:
        return int(sum(self.presses.values()))

    @property
    def total(self) -> int:
        return self.stick_onsets + self.button_presses

    def summary(self) -> dict:
        """{"inputs", "stick_onsets", "button_presses", "presses_<role>": ...}."""
        out = {"inputs": self.total, "stick_onsets": self.stick_onsets, "button_presses": self.button_presses}
        for role in ("deadman", "grasp", "wrist", "toggle", "cancel"):
            out[f"presses_{role}"] = int(self.presses.get(role, 0))
        return out


__all__ = ["InputCounter", "BUTTON_ROLES"]
