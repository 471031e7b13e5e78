"""The scripted user's settings, what it sees and what it sends (no ROS).

:class:`UserConfig` (its habits), :class:`Percept` (what it sees at an instant) and
:class:`JoyOutput` (one Joy message); the behaviour is :class:`fastorient.teleop.user_model.UserModel`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

#: The states of the grasp as the user sees them (``Percept.grasp``).
GRASP_STATES = ("idle", "running", "succeeded", "failed", "refused")
#: :attr:`UserModel.phase` values.
PHASES = ("reacting", "toggle", "drive", "release", "press", "wait_grasp", "grasping", "done", "gave_up")


@dataclass(frozen=True)
class UserConfig:
    """The user's habits (seconds, metres, radians; the image offset in half-heights).

    Attributes:
        auto_wrist: the user works with automatic wrist control on (else turns it with buttons);
            when the pad's state at start differs (``UserModel(auto_wrist_at_start=...)``) the
            user first presses the toggle button.
        reaction_time, reaction_sd: [s] mean and spread of the user's delay (drawn once per
            user, kept within 0.15..0.6 s).
        decision_period, decision_sd: [s] time between re-plans of the sticks (drawn each time).
        stick_tau: [s] time constant of the thumb following a plan.
        gain_lateral: stick deflection per half-height of image offset.
        gain_spread: log-normal spread of the user's gains (drawn once per user).
        amplitude_sd: log-normal spread of each plan's amplitude (over/undershoot).
        stick_noise, stick_noise_rel: tremor sd of a held stick: absolute + relative.
        offset_noise: [half-heights] sd of the perceived image offset.
        distance_noise: relative sd of the perceived distance.
        angle_noise: [rad] sd of the perceived wrist error.
        noise_tau: [s] how long a perception error lasts (it drifts rather than flickers).
        centre_start, centre_stop: [half-heights] start centring beyond, stop within.
        grasp_centre: [half-heights] the grasp waits until the object looks this close to the centre.
        target_distance: [m] (low, high): the user's grasping distance, drawn once per user.
        distance_tol: [m] close enough to that distance.
        full_forward: [m] beyond the target distance by this much: full forward stick.
        min_forward: smallest forward deflection the user bothers with.
        min_lateral: smallest sideways deflection the user makes (a push, not a creep).
        wrist_tolerance: [rad] the grasp waits until the wrist looks within this (10 deg).
        wrist_start: [rad] (auto off) press a wrist button when the wrist looks further off.
        wrist_aim: [rad] (auto off) release it once the wrist looks within this ...
        anticipation: ... plus this fraction of the turn made during the user's own delay.
        wait_auto_wrist: [s] (auto on) how long the user waits for the wrist before grasping anyway.
        confirm_time: [s] the pad still (and the view ready) this long before the grasp press.
        press_time: [s] a button press lasts this long.
        grasp_ack_timeout: [s] no sign of a grasp this long after the press: taken as refused.
        max_attempts: grasp presses in all (refused and failed ones count).
        stuck_time: [s] pushing this long with nothing moving in view: release the deadman for a
            message and grip it again.
        one_thumb: the forward stick and the wrist buttons are under one thumb (one at a time).
        trigger_axes: axes that rest at +1 (the Xbox pad's triggers); the others rest at 0.
    """

    auto_wrist: bool = True
    reaction_time: float = 0.30
    reaction_sd: float = 0.05
    decision_period: float = 0.25
    decision_sd: float = 0.05
    stick_tau: float = 0.08
    gain_lateral: float = 2.5
    gain_spread: float = 0.25
    amplitude_sd: float = 0.2
    stick_noise: float = 0.02
    stick_noise_rel: float = 0.08
    offset_noise: float = 0.01
    distance_noise: float = 0.04
    angle_noise: float = math.radians(2.0)
    noise_tau: float = 0.5
    centre_start: float = 0.10
    centre_stop: float = 0.04
    grasp_centre: float = 0.12
    target_distance: Tuple[float, float] = (0.27, 0.33)
    distance_tol: float = 0.02
    full_forward: float = 0.06
    min_forward: float = 0.3
    min_lateral: float = 0.25
    wrist_tolerance: float = math.radians(10.0)
    wrist_start: float = math.radians(7.0)
    wrist_aim: float = math.radians(3.0)
    anticipation: float = 0.5
    wait_auto_wrist: float = 3.0
    confirm_time: float = 0.3
    press_time: float = 0.15
    grasp_ack_timeout: float = 2.0
    max_attempts: int = 3
    stuck_time: float = 1.5
    one_thumb: bool = True
    trigger_axes: Tuple[int, ...] = (2, 5)

    def __post_init__(self):
        positive = ("reaction_time", "decision_period", "noise_tau", "stick_tau", "gain_lateral", "centre_start",
                    "centre_stop", "grasp_centre", "distance_tol", "full_forward", "wrist_tolerance",
                    "wrist_start", "wrist_aim", "confirm_time", "press_time", "grasp_ack_timeout", "stuck_time")
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        for name in ("reaction_sd", "decision_sd", "gain_spread", "amplitude_sd", "stick_noise",
                     "stick_noise_rel", "offset_noise", "distance_noise", "angle_noise",
                     "anticipation", "wait_auto_wrist"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be >= 0, got {value!r}")
        if self.centre_stop >= self.centre_start:
            raise ValueError("centre_stop must be below centre_start")
        if not self.wrist_aim < self.wrist_start <= self.wrist_tolerance:
            raise ValueError("expected wrist_aim < wrist_start <= wrist_tolerance")
        lo, hi = self.target_distance
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi):
            raise ValueError("target_distance must be (low, high) with 0 < low <= high, "
                             f"got {self.target_distance!r}")
        for name in ("min_forward", "min_lateral"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {getattr(self, name)!r}")
        if int(self.max_attempts) != self.max_attempts or self.max_attempts < 1:
            raise ValueError(f"max_attempts must be an integer >= 1, got {self.max_attempts!r}")


@dataclass(frozen=True)
class Percept:
    """What the user sees at time ``t``.

    Attributes:
        t: [s] when (monotonic; the clock of :meth:`UserModel.step`).
        visible: the object is in the wrist image.
        offset: (x right, y down) of the object's centre from the image centre, in half-heights
            of the image.
        distance: [m] camera to the object.
        wrist_error: [rad] the angle from the fingers' closing axis (the image's x axis) to the
            object's perpendicular, counter-clockwise on screen, in (-pi/2, pi/2]; NaN = nothing
            to align (a round object) or not known.
        grasp: one of :data:`GRASP_STATES`: the state of the newest grasp request; a source
            reports "idle" from the user's grasp press until it knows that request's fate (the
            model takes only percepts stamped after its press as the answer).
    """

    t: float
    visible: bool
    offset: Tuple[float, float] = (0.0, 0.0)
    distance: float = math.nan
    wrist_error: float = math.nan
    grasp: str = "idle"


@dataclass(frozen=True)
class JoyOutput:
    """One Joy message: ``axes`` and ``buttons`` in the pad's layout, and the user's phase."""

    t: float
    axes: Tuple[float, ...]
    buttons: Tuple[int, ...]
    phase: str


__all__ = ["UserConfig", "Percept", "JoyOutput", "GRASP_STATES", "PHASES"]
