"""When the scripted user presses and lets go of the wrist buttons (no ROS).

With automatic wrist control off, :class:`~fastorient.teleop.user_model.UserModel` turns the
wrist with the pad's two wrist buttons; :class:`WristButtons` decides which one it holds,
watching the wrist error continuously (unlike the sticks, which it re-plans now and then):

- it presses while the wrist looks more than ``UserConfig.wrist_start`` off, once its last
  release is in view and, with ``one_thumb``, the thumb is not on the forward stick; the press
  is planned to last as long as the turn should take at the pad's ``scale_wrist`` (off by a
  log-normal factor, ``amplitude_sd``);
- it lets go at the planned end, on seeing the wrist within ``wrist_aim`` (plus ``anticipation``
  of the turn made during its own delay) or on seeing it overshoot;
- a second (plus its delay) after a press it checks that the scene turned the way it should; if
  not (a joint limit) it lets go and turns the other way, the long way round.

The button to hold is +1 (ccw, the scene turns counter-clockwise in the image), -1 (cw) or 0.
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np

from fastorient.teleop.joystick import JoystickConfig
from fastorient.teleop.user_types import Percept, UserConfig
from fastorient.vision.axial import wrap_axial


class WristButtons:
    """The user's use of the wrist buttons (see the module docstring).

    Args:
        config: the user's habits.
        pad: the pad's layout and scales (``scale_wrist``: the buttons' turning speed).
        rng: the user's ``numpy.random.Generator`` (the planned length of each press).
    """

    def __init__(self, config: UserConfig, pad: JoystickConfig, rng: np.random.Generator):
        self.config = config
        self.pad = pad
        self.rng = rng
        self._since: Optional[float] = None   # the wrist button held since
        self._e0, self._checked = 0.0, False   # the error when pressed; progress checked
        self._prev = 0.0                   # the error last seen while turning
        self._until = math.inf             # the planned end of the press
        self._blocked = 0                  # a wrist direction that did not help (a joint limit)
        self._released_t = -math.inf       # the last wrist release / motion stop

    def wants(self, p: Percept, auto_wrist: bool) -> bool:
        """The user would turn the wrist (it looks more than ``wrist_start`` off)."""
        return (not auto_wrist and p.visible and math.isfinite(p.wrist_error)
                and abs(p.wrist_error) > self.config.wrist_start)

    def watch(self, p: Percept, t: float, wrist: int, forward: float, auto_wrist: bool,
              reaction_time: float, anticipation: float) -> int:
        """The wrist button to hold from ``t`` on, having seen ``p`` while holding ``wrist``
        with the forward stick planned at ``forward``."""
        cfg = self.config
        if auto_wrist or not p.visible or not math.isfinite(p.wrist_error):
            if wrist:
                return self._release(t)
            return wrist
        e = p.wrist_error
        if wrist:
            # The user lets go a little early, knowing the wrist keeps turning while they react.
            lead = anticipation * self.pad.scale_wrist * reaction_time
            # Seen passing zero (not the +-90 deg seam, when going the long way round): overshot.
            prev, self._prev = self._prev, e
            overshot = prev * e < 0 and abs(prev - e) < math.pi / 2
            if overshot or abs(e) <= cfg.wrist_aim + lead or t >= self._until:
                self._blocked = 0
                return self._release(t)
            if not self._checked and t - self._since > 1.0 + reaction_time:
                # A second after pressing: has the scene turned the way it should?
                self._checked = True
                if wrist * wrap_axial(e - self._e0) < math.radians(5.0):
                    self._blocked = wrist     # not that way (a joint limit): the other way
                    return self._release(t)
            return wrist
        thumb_busy = cfg.one_thumb and forward != 0.0
        if abs(e) > cfg.wrist_start and not thumb_busy and p.t >= self._released_t:
            # ccw (+) turns the scene counter-clockwise in the image: the error grows.
            direction = -1 if e > 0 else 1
            wrist = -direction if direction == self._blocked else direction
            self._since, self._e0, self._checked = t, e, False
            self._prev = e
            # A planned press: as long as the turn should take (off by the amplitude error); the
            # user also lets go early when it looks aligned, or on seeing it overshoot.
            turn = abs(e) if wrist == direction else math.pi - abs(e)
            amp = math.exp(self.rng.normal(0.0, cfg.amplitude_sd))
            self._until = t + turn / self.pad.scale_wrist * amp
        return wrist

    def _release(self, t: float) -> int:
        self._since = None
        self._released_t = t
        return 0


__all__ = ["WristButtons"]
