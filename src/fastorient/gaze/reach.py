"""Gaze reach and grasp: fixations on the table -> the wrist camera above that point -> a grasp
when the user confirms on an object FastOrient sees (no ROS).

The user looks; the arm goes; the wrist is not the user's (the automatic wrist control turns it
while the camera moves, the grasp supervisor does it for the grasp).

- **Where**: consecutive fixations within ``same_radius`` of each other (gaps up to ``max_gap``)
  are one *look* at one place, its centre the fixations' duration-weighted mean. A look that has
  lasted ``retarget_time`` becomes the target: the camera goes to ``approach_height`` above it,
  its optical axis turned straight down on the way (``level``; never about the optical axis),
  with a proportional, capped twist in the camera's optical frame.
- **Centring**: above it, FastOrient's target within ``capture_radius`` of the image centre
  (and within ``max_centring`` of the look) becomes the place the camera goes to: the gaze on the
  table is a few centimetres off (the tracker's accuracy, the parallax of an object's height).
- **Confirm** (``confirm``): ``dwell`` -- the look goes on for ``dwell_time`` after the camera
  arrived; ``double_blink`` -- two blinks within ``double_blink_window`` while the camera is
  there; ``button`` -- a button press then. The grasp starts only when FastOrient's target, in a
  frame taken after the arrival and not older than ``detection_timeout``, lies within
  ``centre_radius`` of the image centre: an object, never bare table.
- **Cancel**: while the grasp is still looking (stages ORIENT, SERVO, or before the first
  feedback), a new look farther than ``cancel_radius`` from the grasped place cancels it.
- **After a grasp** that succeeded the arm holds still (the user watching the lifted object
  would otherwise send it after its own parallax) until the gaze leaves the surface for
  ``gaze_timeout``; then looks drive it again.
- **Safety**: no gaze for ``gaze_timeout`` (a dead tracker, lost samples) holds the arm still
  until a new look; so does a missing camera pose (the caller passes None). Nothing moves while
  a grasp runs: the supervisor owns the arm.

Radii on the image are in units of the image's half-height from its centre.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

CONFIRM_MODES = ("dwell", "double_blink", "button")
#: Grasp stages during which looking elsewhere cancels ("" = no feedback yet).
BEFORE_GRASP = ("", "IDLE", "ORIENT", "SERVO")
DOWN = np.array([0.0, 0.0, -1.0])


@dataclass(frozen=True)
class ReachConfig:
    """Gaze reach's parameters (m, s, rad; image radii in half-heights)."""

    approach_height: float = 0.30
    max_speed: float = 0.15
    gain: float = 1.5
    max_angular: float = 0.5
    angular_gain: float = 2.0
    level: bool = True
    arrive_tolerance: float = 0.01
    arrive_tilt: float = math.radians(3.0)
    same_radius: float = 0.08
    retarget_time: float = 0.3
    max_gap: float = 0.6
    confirm: str = "dwell"
    dwell_time: float = 1.5
    double_blink_window: float = 1.0
    centre_radius: float = 0.25
    capture_radius: float = 0.9
    max_centring: float = 0.10
    object_height: float = 0.02
    cancel_radius: float = 0.12
    gaze_timeout: float = 0.5
    detection_timeout: float = 0.5

    def __post_init__(self):
        if self.confirm not in CONFIRM_MODES:
            raise ValueError(f"confirm must be one of {', '.join(CONFIRM_MODES)}, got {self.confirm!r}")
        for name, value in self.__dict__.items():
            if name in ("confirm", "level"):
                continue
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"gaze reach {name} must be a finite number >= 0, got {value!r}")
        for name in ("approach_height", "max_speed", "arrive_tolerance", "same_radius", "gaze_timeout",
                     "detection_timeout"):
            if getattr(self, name) <= 0:
                raise ValueError(f"gaze reach {name} must be > 0")


@dataclass
class Look:
    """Consecutive fixations on one place."""

    start: float
    last: float                  # the end of its newest fixation
    parts: dict = field(default_factory=dict)   # fixation start -> (duration, centroid)

    @property
    def centre(self) -> np.ndarray:
        weights = np.array([max(d, 1e-3) for d, _ in self.parts.values()])
        pts = np.array([c for _, c in self.parts.values()])
        return (weights[:, None] * pts).sum(axis=0) / weights.sum()

    def age(self, t: float) -> float:
        return t - self.start

    def takes(self, fix, radius: float, max_gap: float = math.inf) -> bool:
        """The fixation is part of this look: one of its own, or close to it and not later
        than ``max_gap`` after its last one."""
        if fix.start in self.parts:
            return True
        return (fix.start - self.last <= max_gap
                and float(np.linalg.norm(fix.centroid - self.centre)) <= radius)

    def add(self, fix) -> None:
        self.parts[fix.start] = (fix.duration, np.asarray(fix.centroid, float))
        self.last = max(self.last, fix.end)


@dataclass(frozen=True)
class ReachCommand:
    """One :meth:`GazeReach.update`.

    Attributes:
        twist: camera twist (vx, vy, vz, wx, wy, wz) in the optical frame, or None: publish
            nothing (a grasp runs, or the arm is already still).
        start_grasp, cancel_grasp: send / cancel the grasp goal now.
        state: idle, reaching, hovering, holding (no gaze or pose: arm still), grasping,
            cancelling.
        reason: why, in words.
        target: the camera's goal position (3,) or None.
        dwell: fraction of the confirm's dwell held so far (0..1).
    """

    twist: Optional[tuple]
    start_grasp: bool = False
    cancel_grasp: bool = False
    state: str = "idle"
    reason: str = ""
    target: Optional[np.ndarray] = None
    dwell: float = 0.0


ZERO_TWIST = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


class GazeReach:
    """The state machine; see the module's docstring. Times in seconds, one clock for all."""

    def __init__(self, config: ReachConfig = ReachConfig()):
        self.config = config
        self.state = "idle"
        self.target_look: Optional[Look] = None    # where the camera goes
        self.candidate: Optional[Look] = None       # a newer look, not yet long enough
        self._centred: Optional[np.ndarray] = None  # FastOrient's target on the table (xy)
        self._arrived_at: Optional[float] = None
        self._dwell_from: Optional[float] = None
        self._last_gaze: Optional[float] = None
        self._detection = None                      # (t, found, offset (2,), ground xy or None)
        self._blinks: list = []
        self._button: Optional[float] = None
        self._moving = False
        self._stage = ""
        self._grasp_place: Optional[np.ndarray] = None
        self._cancel_due = False
        self._resume_after: Optional[float] = None  # gaze was lost then: wait for a new fixation
        self._holding = False               # a grasp succeeded: paused until the gaze leaves
        self.reason = ""
        self.grasps = 0

    # ------------------------------------------------------------------ inputs
    def gaze(self, t: float) -> None:
        """A usable gaze sample arrived (the tracker is alive)."""
        self._last_gaze = t if self._last_gaze is None else max(self._last_gaze, t)

    def fixation(self, fix) -> None:
        """A fixation event (:class:`~fastorient.gaze.fixation.Fixation`, ongoing or final)."""
        c = self.config
        self.gaze(fix.end)
        if self._resume_after is not None and fix.end > self._resume_after:
            self._resume_after = None       # the gaze is back: a new fixation, move again
        # the target takes a fixation on its place after any gap (the dwell then starts again)
        if self.target_look is not None and self.target_look.takes(fix, c.same_radius):
            if fix.start - self.target_look.last > c.max_gap:
                self._dwell_from = None
            self.target_look.add(fix)
            self.candidate = None
            if self._dwell_from is None:
                self._dwell_from = fix.start
            return
        if self.candidate is None or not self.candidate.takes(fix, c.same_radius, c.max_gap):
            self.candidate = Look(fix.start, fix.end)
        self.candidate.add(fix)
        if self.candidate.last - self.candidate.start >= c.retarget_time:
            self._retarget()

    def _retarget(self) -> None:
        look, self.candidate = self.candidate, None
        if self._holding:
            return                          # after a grasp: looks do nothing until the gaze left
        if self.state in ("grasping", "cancelling"):
            if self.state == "grasping" and self._stage in BEFORE_GRASP and \
                    np.linalg.norm(look.centre[:2] - self._grasp_place[:2]) > self.config.cancel_radius:
                self._cancel_due = True
                self.target_look = look
            elif self.state == "cancelling":
                self.target_look = look
            return
        self.target_look = look
        self._centred = None
        self._arrived_at = None
        self._dwell_from = look.start
        self._blinks.clear()
        self._button = None

    def blink(self, t: float) -> None:
        """A blink (its start time)."""
        self._blinks = [b for b in self._blinks if t - b <= self.config.double_blink_window] + [t]

    def button(self, t: float) -> None:
        """The confirm button was pressed."""
        self._button = t

    def detection(self, t: float, found: bool, offset=None, ray_origin=None, ray_direction=None) -> None:
        """FastOrient's result on the wrist frame taken at ``t``: ``offset`` = its target's
        centroid from the image centre (half-heights); the centroid's ray (world) when known."""
        ground = None
        if found and ray_origin is not None and ray_direction is not None and self.target_look is not None:
            o, d = np.asarray(ray_origin, float), np.asarray(ray_direction, float)
            plane_z = self.target_look.centre[2] + self.config.object_height
            if d[2] < -1e-6:
                ground = o + d * (plane_z - o[2]) / d[2]
        self._detection = (t, bool(found), None if offset is None else np.asarray(offset, float), ground)
        c = self.config
        if (found and offset is not None and ground is not None and self.state in ("reaching", "hovering")
                and self._near_height() and np.linalg.norm(offset) <= c.capture_radius
                and np.linalg.norm(ground[:2] - self.target_look.centre[:2]) <= c.max_centring):
            self._centred = ground[:2].copy()

    def grasp_feedback(self, stage: str) -> None:
        self._stage = stage or ""

    def grasp_done(self, t: float, success: bool) -> None:
        """The grasp goal ended (any way): the user looks again to go on."""
        if self.state not in ("grasping", "cancelling"):
            return
        self.reason = "grasp succeeded" if success else "grasp ended without success"
        cancelled = self.state == "cancelling"
        self.state = "idle"
        self._stage = ""
        self._cancel_due = False
        self._moving = False
        if not cancelled:
            self._holding = bool(success)
            self.target_look = None
        else:
            self.reason = "grasp cancelled: going to the new look"
        self.candidate = None
        self._centred = None
        self._arrived_at = None
        self._dwell_from = None if self.target_look is None else t
        self._detection = None

    # ------------------------------------------------------------------ output
    def _goal(self) -> np.ndarray:
        c = self.target_look.centre
        xy = self._centred if self._centred is not None else c[:2]
        return np.array([xy[0], xy[1], c[2] + self.config.approach_height])

    def _near_height(self) -> bool:
        pos = getattr(self, "_pos", None)
        if pos is None or self.target_look is None:
            return False
        return abs(pos[2] - self._goal()[2]) < 0.03 and getattr(self, "_tilt", math.pi) < math.radians(10)

    def _object_in_centre(self) -> bool:
        d = self._detection
        c = self.config
        if d is None or self._arrived_at is None:
            return False
        t, found, offset, _ = d
        return (found and offset is not None and t >= self._arrived_at
                and self._now - t <= c.detection_timeout and float(np.linalg.norm(offset)) <= c.centre_radius)

    def _confirmed(self, t: float) -> tuple[bool, float]:
        c = self.config
        if self._arrived_at is None:
            return False, 0.0
        if c.confirm == "dwell":
            looking = self.target_look is not None and t - self.target_look.last <= c.max_gap \
                and self._dwell_from is not None
            if not looking:
                return False, 0.0
            held = t - max(self._dwell_from, self._arrived_at)
            return held >= c.dwell_time, min(1.0, max(0.0, held / c.dwell_time)) if c.dwell_time > 0 else 1.0
        if c.confirm == "double_blink":
            recent = [b for b in self._blinks if b >= self._arrived_at and t - b <= c.double_blink_window]
            return len(recent) >= 2, 0.5 * min(2, len(recent))
        return self._button is not None and self._button >= self._arrived_at, 0.0

    def _stop(self, state: str, reason: str) -> ReachCommand:
        was = self._moving
        self._moving = False
        self.state, self.reason = state, reason
        target = None if self.target_look is None else self._goal()
        return ReachCommand(ZERO_TWIST if was else None, state=state, reason=reason, target=target)

    def update(self, t: float, position=None, rotation=None) -> ReachCommand:
        """The command at time ``t`` with the camera's pose (world position (3,), rotation 3x3
        with columns x right, y down, z forward), or None when it is not known."""
        c = self.config
        self._now = t
        if self.state == "cancelling":
            return ReachCommand(None, state="cancelling", reason="waiting for the grasp to end")
        if self.state == "grasping":
            if self._cancel_due:
                self._cancel_due = False
                self.state = "cancelling"
                self.reason = "looked elsewhere before GRASP: cancelling the grasp"
                return ReachCommand(None, cancel_grasp=True, state="cancelling", reason=self.reason)
            return ReachCommand(None, state="grasping", reason=f"grasp running ({self._stage or 'starting'})")
        if self._holding:
            if self._last_gaze is None or t - self._last_gaze > c.gaze_timeout:
                self._holding = False       # the user looked away: gaze drives again
                self.candidate = None
            else:
                return self._stop("holding", "holding the grasped object: look off the table to go on")
        if self.target_look is None:
            return self._stop("idle", "no look on the table yet")
        if self._last_gaze is None or t - self._last_gaze > c.gaze_timeout:
            self._resume_after = t if self._resume_after is None else self._resume_after
            return self._stop("holding", f"no gaze for {c.gaze_timeout:g} s: arm still")
        if self._resume_after is not None:
            return self._stop("holding", "the gaze is back: waiting for a new fixation")
        if position is None or rotation is None:
            return self._stop("holding", "no camera pose: arm still")
        pos, rot = np.asarray(position, float), np.asarray(rotation, float)
        self._pos = pos
        z_axis = rot[:, 2]
        self._tilt = math.acos(max(-1.0, min(1.0, float(np.dot(z_axis, DOWN)))))
        goal = self._goal()
        error = goal - pos
        dist = float(np.linalg.norm(error))
        tilt_ok = not c.level or self._tilt <= c.arrive_tilt
        if dist <= c.arrive_tolerance and tilt_ok:
            if self._arrived_at is None:
                self._arrived_at = t
            confirmed, progress = self._confirmed(t)
            if confirmed:
                if self._object_in_centre():
                    return self._start_grasp(t)
                reason = "confirmed, but FastOrient sees no object at the image centre: no grasp"
                if c.confirm != "dwell":
                    self._blinks.clear()
                    self._button = None
            else:
                reason = f"above the look, waiting for the {c.confirm.replace('_', ' ')}"
            cmd = self._stop("hovering", reason)
            return ReachCommand(cmd.twist, state=cmd.state, reason=reason, target=goal, dwell=progress)
        v = c.gain * error
        speed = float(np.linalg.norm(v))
        if speed > c.max_speed:
            v *= c.max_speed / speed
        w = np.zeros(3)
        if c.level:
            axis = np.cross(z_axis, DOWN)
            s = float(np.linalg.norm(axis))
            if s > 1e-9:
                rate = min(c.max_angular, c.angular_gain * self._tilt)
                w = axis / s * rate
        self._moving = True
        self.state, self.reason = ("hovering" if self._arrived_at is not None else "reaching"), \
            f"camera {dist * 100:.1f} cm from above the look"
        lin, ang = rot.T @ v, rot.T @ w
        ang[2] = 0.0   # never about the optical axis: the wrist is the automatic wrist's
        return ReachCommand(tuple(float(x) for x in (*lin, *ang)), state=self.state, reason=self.reason,
                            target=goal, dwell=self._confirmed(t)[1])

    def _start_grasp(self, t: float) -> ReachCommand:
        self.state = "grasping"
        self._stage = ""
        self._grasp_place = self.target_look.centre.copy()
        self.candidate = None
        self.grasps += 1
        self.reason = "confirmed on the object at the image centre: grasp"
        was = self._moving
        self._moving = False
        return ReachCommand(ZERO_TWIST if was else None, start_grasp=True, state="grasping",
                            reason=self.reason, target=self._goal())


__all__ = ["GazeReach", "ReachConfig", "ReachCommand", "Look", "CONFIRM_MODES", "BEFORE_GRASP", "ZERO_TWIST"]
