"""The scripted user's hand on the pad (no ROS): from what it means to do to a Joy message.

:class:`Hand` turns a plan of :class:`~fastorient.teleop.user_model.UserModel` (stick
deflections along camera x, y, z in [-1, 1], the deadman, other buttons) into one
:class:`~fastorient.teleop.user_types.JoyOutput` in the pad's layout
(:class:`~fastorient.teleop.joystick.JoystickConfig`: which axis moves the camera which way,
the button indices, the message's sizes). The thumb follows the plan with a lag
(``UserConfig.stick_tau``), a released stick springs back to the centre, a held one trembles
(``stick_noise`` plus ``stick_noise_rel`` of its deflection), and the ``trigger_axes`` rest at +1.
"""
from __future__ import annotations

import math
from typing import Tuple

import numpy as np

from fastorient.teleop.input_counter import BUTTON_ROLES
from fastorient.teleop.joystick import JoystickConfig
from fastorient.teleop.user_types import JoyOutput, UserConfig


def _layout_sizes(pad: JoystickConfig) -> Tuple[int, int]:
    """(axes, buttons) of a Joy message for ``pad`` (its counts, else the Xbox pad's 8 and 11)."""
    used_axes = max(pad.axis_linear.values(), default=-1) + 1
    used_buttons = max((getattr(pad, n) for n in BUTTON_ROLES), default=-1) + 1
    return (pad.axes_count or max(used_axes, 8)), (pad.buttons_count or max(used_buttons, 11))


class Hand:
    """The user's thumb on the sticks and fingers on the buttons (see the module docstring).

    Args:
        config: the user's habits (the thumb's lag and tremor, the trigger axes).
        pad: the pad's layout and scales.
        rng: the user's ``numpy.random.Generator`` (the tremor).
    """

    def __init__(self, config: UserConfig, pad: JoystickConfig, rng: np.random.Generator):
        self.config = config
        self.pad = pad
        self.rng = rng
        self.n_axes, self.n_buttons = _layout_sizes(pad)
        self.stick = np.zeros(3)            # the thumb's deflection along camera x, y, z

    def send(self, t, dt, plan_xyz, phase: str, deadman: bool = False, buttons=()) -> JoyOutput:
        """The Joy message at ``t``, ``dt`` after the last, with the thumb heading for ``plan_xyz``
        and ``buttons`` (indices) and the deadman (if ``deadman``) held; ``phase`` is the user's."""
        cfg, pad, rng = self.config, self.pad, self.rng
        plan = np.asarray(plan_xyz, dtype=float)
        k = 1.0 - math.exp(-dt / cfg.stick_tau) if dt > 0 else 0.0
        self.stick += (plan - self.stick) * k
        released = (plan == 0.0) & (np.abs(self.stick) < 0.03)
        self.stick[released] = 0.0          # a released stick springs back to the centre
        axes = [0.0] * self.n_axes
        for i in cfg.trigger_axes:
            if 0 <= i < self.n_axes:
                axes[i] = 1.0
        for j, name in enumerate("xyz"):
            index = pad.axis_linear.get(name)
            if index is None or index >= self.n_axes or self.stick[j] == 0.0:
                continue
            s = self.stick[j]
            s += rng.normal(0.0, cfg.stick_noise + cfg.stick_noise_rel * abs(s))
            scale = pad.scale_linear.get(name, 0.0)
            axes[index] = float(np.clip(math.copysign(1.0, scale) * s, -1.0, 1.0)) if scale else 0.0
        pressed = [0] * self.n_buttons
        if deadman and pad.enable_button >= 0:
            pressed[pad.enable_button] = 1
        for b in buttons:
            if 0 <= b < self.n_buttons:
                pressed[b] = 1
        return JoyOutput(t=t, axes=tuple(axes), buttons=tuple(pressed), phase=phase)


__all__ = ["Hand"]
