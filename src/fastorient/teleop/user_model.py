"""A scripted user: drives the wrist camera to an object with a gamepad, as a person would (no ROS).

:class:`UserModel` stands for the person at the pad in benchmarks and tests. It sees what a user
sees (a :class:`Percept`: where the object is in the wrist image, how far away it is, how far the
fingers are from closing across it, what the grasp is doing) and answers with sensor_msgs/Joy
axes and buttons in the pad's layout (:class:`~fastorient.teleop.joystick.JoystickConfig`; the
defaults are the Xbox pad's). Whoever builds the percepts may read the simulator's truth: it
stands for the user's intent and eyes, never for the grasp path.

How it behaves (every random draw from one seeded ``numpy.random.Generator``):

- **reaction time**: it acts at time t on what it saw ``reaction_time`` earlier (drawn per user);
  before its first percept is that old it does nothing;
- **intermittent corrections**: it re-plans its stick deflections every ``decision_period``
  (drawn per decision) and holds them in between; each plan's amplitude is off by a log-normal
  factor (``amplitude_sd``), so it over- and undershoots and corrects, and with its delay it
  overshoots a target it approaches fast;
- **noise**: what it sees is off by errors that drift (image offset, relative distance, angle;
  time constant ``noise_tau``; :mod:`~fastorient.teleop.user_eyes`), the thumb follows a plan
  with a lag (``stick_tau``) and a signal-dependent tremor (:mod:`~fastorient.teleop.user_hand`);
- **the task**: hold the deadman; centre the object with the stick that moves the camera in the
  image plane (start when it is more than ``centre_start`` half-heights off, stop within
  ``centre_stop``); move forward (or back) until it is at its chosen distance (drawn per user
  from ``target_distance``); with automatic wrist control off, turn the wrist with the two wrist
  buttons (pressed while it looks more than ``wrist_start`` off, each press planned to last as
  long as the turn should take, let go early once it looks within ``wrist_aim`` or overshot; see
  :mod:`~fastorient.teleop.user_wrist`) -- the grasp waits until it looks within
  ``wrist_tolerance`` (10 deg); with it on, wait up to
  ``wait_auto_wrist`` s for the wrist to get there. The forward stick and the wrist buttons are
  under one thumb (the Xbox pad's right stick and X/Y): with ``one_thumb`` it does one at a
  time, forward first;
- **the grasp**: when the object looks centred, at its distance and aligned, and the pad has
  been still for ``confirm_time``, it releases the deadman and presses grasp for ``press_time``;
  then it waits for the grasp (``Percept.grasp``). A refused or failed grasp is retried from
  where it is, up to ``max_attempts`` presses in all; a succeeded one ends the task. Pushing
  for ``stuck_time`` while nothing in view moves, it lets go of the deadman for one message and
  grips it again (teleop_node ignores a deadman held since before a grasp ended).

This module holds the task: the phases above, the stick plans and the grasp. The user's eyes
(the delay and the perception errors) are :class:`~fastorient.teleop.user_eyes.Eyes`, its hand
(from a plan to a Joy message) :class:`~fastorient.teleop.user_hand.Hand`, its use of the wrist
buttons :class:`~fastorient.teleop.user_wrist.WristButtons`. Its settings, percepts and outputs
(:mod:`~fastorient.teleop.user_types`) and the input counter are re-exported here.

Inputs are counted from the Joy stream by :class:`~fastorient.teleop.input_counter.InputCounter`
(an onset of a stick axis, or a rising edge of a button; see there).

Example::

    user = UserModel(UserConfig(auto_wrist=False), seed=7)
    counter = InputCounter(user.pad)
    out = user.step(Percept(t, visible=True, offset=(0.2, -0.1), distance=0.33,
                            wrist_error=math.radians(40)))
    counter.add(out.axes, out.buttons)     # publish out.axes / out.buttons as a Joy
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from fastorient.teleop.input_counter import InputCounter
from fastorient.teleop.joystick import JoystickConfig
from fastorient.teleop.user_eyes import Eyes
from fastorient.teleop.user_hand import Hand
from fastorient.teleop.user_types import GRASP_STATES, PHASES, JoyOutput, Percept, UserConfig
from fastorient.teleop.user_wrist import WristButtons
from fastorient.vision.axial import wrap_axial


@dataclass
class _Plan:
    lateral: Tuple[float, float] = (0.0, 0.0)   # camera x, y in [-1, 1]
    forward: float = 0.0                         # camera z in [-1, 1]
    wrist: int = 0                               # +1 ccw button, -1 cw button, 0 none


class UserModel:
    """The scripted user (see the module docstring).

    Args:
        config: the user's habits.
        pad: the pad's layout and scales (which axis moves the camera which way, the buttons,
            the wrist buttons' turning speed ``scale_wrist``).
        seed: an int or a ``numpy.random.Generator``: every draw comes from it.
        auto_wrist_at_start: the state of automatic wrist control when the user starts.
    """

    def __init__(self, config: Optional[UserConfig] = None, pad: Optional[JoystickConfig] = None,
                 seed=0, auto_wrist_at_start: Optional[bool] = None):
        self.config = cfg = config or UserConfig()
        self.pad = pad or JoystickConfig()
        self.rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        if pad is not None and self.pad.enable_button < 0 and self.pad.require_enable_button:
            raise ValueError("the pad has no deadman button")
        for name in ("grasp_button",) + (() if cfg.auto_wrist else ("wrist_ccw_button", "wrist_cw_button")):
            if getattr(self.pad, name) < 0:
                raise ValueError(f"the pad has no {name}: the user cannot do the task")
        self._hand = Hand(cfg, self.pad, self.rng)
        rng = self.rng
        # The user's own constants.
        self.reaction_time = float(np.clip(rng.normal(cfg.reaction_time, cfg.reaction_sd), 0.15, 0.6))
        self.gain = cfg.gain_lateral * float(math.exp(rng.normal(0.0, cfg.gain_spread)))
        self.target_distance = float(rng.uniform(*cfg.target_distance))
        self.anticipation = (float(np.clip(rng.normal(cfg.anticipation, 0.15), 0.0, 1.0))
                             if cfg.anticipation else 0.0)
        self.auto_wrist = cfg.auto_wrist if auto_wrist_at_start is None else bool(auto_wrist_at_start)
        self.phase = "reacting"
        self.attempts = 0
        self._eyes = Eyes(cfg, self.rng)
        self._wrist = WristButtons(cfg, self.pad, self.rng)
        self._t: Optional[float] = None
        self._plan = _Plan()
        self._next_decision = -math.inf
        self._centring = False
        self._still_since: Optional[float] = None
        self._ready_since: Optional[float] = None
        self._press_t: Optional[float] = None
        self._phase_t = 0.0
        self._raw: Optional[Percept] = None
        self._progress = None              # (since, view) while pushing: the view last changed

    # ------------------------------------------------------------------ public
    @property
    def done(self) -> bool:
        """The task is over (grasped, or out of attempts)."""
        return self.phase in ("done", "gave_up")

    @property
    def n_axes(self) -> int:
        """The number of axes in each Joy message."""
        return self._hand.n_axes

    @property
    def n_buttons(self) -> int:
        """The number of buttons in each Joy message."""
        return self._hand.n_buttons

    def step(self, percept: Percept, t: Optional[float] = None) -> JoyOutput:
        """What the user's pad sends at time ``t`` (default ``percept.t``), having seen ``percept``.

        A source slower than the pad may hand the newest percept again, or one taken earlier
        than ``t``; neither ``t`` nor the percepts' stamps may decrease.

        Raises:
            ValueError: time went backwards, a percept from the future, or an unknown grasp state.
        """
        t = float(percept.t if t is None else t)
        if self._t is not None and t < self._t - 1e-9:
            raise ValueError(f"time went backwards: {t} < {self._t}")
        if percept.t > t + 1e-9:
            raise ValueError(f"a percept stamped {percept.t} after the time {t}")
        newest = self._eyes.newest
        if newest is not None and percept.t < newest.t - 1e-9:
            raise ValueError(f"percepts went backwards: {percept.t} < {newest.t}")
        if percept.grasp not in GRASP_STATES:
            raise ValueError(f"grasp must be one of {GRASP_STATES}, got {percept.grasp!r}")
        dt = 0.0 if self._t is None else t - self._t
        self._t = t
        self._eyes.add(percept)
        seen = self._eyes.delayed(t, self.reaction_time)
        if seen is None:
            return self._output(t, dt, (0.0, 0.0, 0.0), deadman=False)
        self._raw = seen                  # motion itself the user sees well (for _stuck)
        return self._act(self._eyes.perceive(seen), t, dt)

    # ----------------------------------------------------------------- acting
    def _set_phase(self, phase, t):
        self.phase, self._phase_t = phase, t

    def _act(self, p: Percept, t: float, dt: float) -> JoyOutput:
        cfg = self.config
        zero = (0.0, 0.0, 0.0)
        if self.phase == "reacting":
            self._set_phase("toggle" if self.auto_wrist != cfg.auto_wrist else "drive", t)
        if self.phase == "toggle":
            if t - self._phase_t < cfg.press_time:
                return self._output(t, dt, zero, buttons=(self.pad.auto_wrist_button,))
            self.auto_wrist = cfg.auto_wrist
            self._set_phase("drive", t)
        if self.phase == "drive":
            return self._drive(p, t, dt)
        if self.phase == "release":      # one message with the deadman up, then the press
            self._press_t = t
            self._set_phase("press", t)
            return self._output(t, dt, zero, buttons=(self.pad.grasp_button,))
        if self.phase == "press":
            if t - self._press_t < cfg.press_time:
                return self._output(t, dt, zero, buttons=(self.pad.grasp_button,))
            self._set_phase("wait_grasp", t)
        if self.phase == "wait_grasp":
            if p.t > self._press_t and p.grasp == "running":
                self._set_phase("grasping", t)
            elif p.t > self._press_t and p.grasp in ("refused", "failed", "succeeded"):
                self._grasp_over(p.grasp, t)
            elif t - self._press_t > cfg.grasp_ack_timeout + self.reaction_time:
                self._grasp_over("refused", t)
        if self.phase == "grasping" and p.grasp in ("succeeded", "failed", "refused"):
            self._grasp_over(p.grasp, t)
        return self._output(t, dt, zero)

    def _grasp_over(self, outcome, t):
        if outcome == "succeeded":
            self._set_phase("done", t)
        elif self.attempts >= self.config.max_attempts:
            self._set_phase("gave_up", t)
        else:
            self._set_phase("drive", t)
            self._next_decision = -math.inf
            self._still_since = self._ready_since = None

    def _drive(self, p: Percept, t: float, dt: float) -> JoyOutput:
        cfg = self.config
        if t >= self._next_decision:
            self._decide(p)
            self._next_decision = t + max(0.08, float(self.rng.normal(cfg.decision_period, cfg.decision_sd)))
        self._plan.wrist = self._wrist.watch(p, t, self._plan.wrist, self._plan.forward, self.auto_wrist,
                                             self.reaction_time, self.anticipation)
        plan = self._plan
        moving = plan.wrist != 0 or plan.forward != 0.0 or any(plan.lateral)
        if self._stuck(moving, t):
            # Pushing and nothing moves (the deadman not taken, a limit): let go and grip again.
            return self._output(t, dt, (*plan.lateral, plan.forward), deadman=False)
        still = not moving and float(np.max(np.abs(self._hand.stick))) < 0.05
        if not still:
            self._still_since = None
        elif self._still_since is None:
            self._still_since = t
        k = 1.5 if self._ready_since is not None else 1.0     # once ready, a wobble does not undo it
        view_ok = (p.visible and math.hypot(*p.offset) <= k * cfg.grasp_centre
                   and abs(p.distance - self.target_distance) <= k * cfg.distance_tol)
        if view_ok and self._ready_since is None:
            self._ready_since = t
        elif not view_ok:
            self._ready_since = None
        wrist_ok = self._wrist_ok(p, t)
        if (view_ok and wrist_ok and self._still_since is not None
                and t - self._still_since >= cfg.confirm_time and p.t >= self._still_since):
            self.attempts += 1
            self._set_phase("release", t)
            self._plan = _Plan()
            return self._output(t, dt, (0.0, 0.0, 0.0), deadman=False)
        buttons = ()
        if plan.wrist:
            buttons = (self.pad.wrist_ccw_button if plan.wrist > 0 else self.pad.wrist_cw_button,)
        return self._output(t, dt, (*plan.lateral, plan.forward), deadman=True, buttons=buttons)

    def _stuck(self, moving: bool, t: float) -> bool:
        """True once the view has not changed for ``stuck_time`` while the user pushes."""
        if not moving:
            self._progress = None
            return False
        raw = self._raw
        e = raw.wrist_error if math.isfinite(raw.wrist_error) else 0.0
        view = (raw.offset[0], raw.offset[1], raw.distance if math.isfinite(raw.distance) else 0.0, e)
        ref = self._progress
        if (ref is None or math.hypot(view[0] - ref[1][0], view[1] - ref[1][1]) > 0.01
                or abs(view[2] - ref[1][2]) > 0.002 or abs(wrap_axial(view[3] - ref[1][3])) > math.radians(1.0)):
            self._progress = (t, view)
            return False
        if t - ref[0] > self.config.stuck_time:
            self._progress = None
            return True
        return False

    def _wrist_ok(self, p, t) -> bool:
        cfg = self.config
        if not math.isfinite(p.wrist_error) or abs(p.wrist_error) <= cfg.wrist_tolerance:
            return True
        # With automatic wrist control the user waits for it, but not for ever.
        return (self.auto_wrist and self._ready_since is not None
                and t - self._ready_since >= cfg.wait_auto_wrist)

    def _decide(self, p: Percept) -> None:
        """A new plan for the sticks from what the user sees (held until the next decision)."""
        cfg, rng = self.config, self.rng
        amp = float(math.exp(rng.normal(0.0, cfg.amplitude_sd)))
        lateral, forward = (0.0, 0.0), 0.0
        if p.visible:
            off = math.hypot(*p.offset)
            if off > cfg.centre_start:
                self._centring = True
            elif off < cfg.centre_stop:
                self._centring = False
            if self._centring:
                lateral = tuple(_push(self.gain * o * amp, cfg.min_lateral) for o in p.offset)
            error = p.distance - self.target_distance
            if abs(error) > cfg.distance_tol:
                push = float(np.clip(abs(error) / cfg.full_forward * amp, cfg.min_forward, 1.0))
                push *= float(np.clip(1.0 - off / 0.6, 0.3, 1.0))   # slow down while off-centre
                forward = math.copysign(push, error)
        else:
            # Lost it: back off, toward where it was last seen.
            last = self._eyes.last_visible
            if last is not None:
                lateral = tuple(float(np.clip(self.gain * o, -1, 1)) for o in last.offset)
            forward = -0.6
        turning = self._plan.wrist
        near = abs(p.distance - self.target_distance) <= 2 * cfg.distance_tol
        if cfg.one_thumb and (turning or self._wrist.wants(p, self.auto_wrist)) and near:
            forward = 0.0     # the thumb is on the wrist buttons (forward is close enough)
        self._plan = _Plan(lateral=lateral, forward=forward, wrist=turning)

    # ----------------------------------------------------------------- output
    def _output(self, t, dt, plan_xyz, deadman: bool = False, buttons=()) -> JoyOutput:
        return self._hand.send(t, dt, plan_xyz, self.phase, deadman, buttons)


def _push(value: float, least: float, band: float = 0.08) -> float:
    """A deflection: none below ``band``, else at least ``least`` and at most 1 in magnitude."""
    if abs(value) < band:
        return 0.0
    return math.copysign(min(1.0, max(abs(value), least)), value)


__all__ = ["UserModel", "UserConfig", "Percept", "JoyOutput", "InputCounter", "GRASP_STATES", "PHASES"]
