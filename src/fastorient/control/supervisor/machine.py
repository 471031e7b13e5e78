"""The grasp supervisor's state machine: observations in, commands out, no ROS, no simulator.

One :class:`GraspSupervisor` runs one grasp from wherever the camera is, on the object in view::

    ORIENT  n_frames (15) new frames with the arm still, each detected as it comes -> their
            axial median (FastOrient.combine)
            -> the wrist rotation by the wrist rules (shortest turn; none for round objects);
            nothing in view -> back off along the optical axis once and look again, then refuse;
            a tilted camera carries the grasp axis onto the table plane and takes it from
            straight above (:mod:`fastorient.control.grasp_geometry`), where a second, shorter
            look corrects the wrist                                 (:mod:`.look`)
    SERVO   the ViSP moment servo (:class:`~fastorient.control.servo_stage.ServoStage`) with
            the wrist held: object centred and at the pre-grasp image area
    GRASP   the final straight move along the optical axis to the grasp depth, bounded by the
            table plane and the gripper's shape, then close the gripper   (:mod:`.grasp`)
    LIFT    raise the gripper straight up (10 cm)
    VERIFY  held: the gripper stalled on the object before closing fully, and its fingers still
            have not closed after the lift; lifted: the camera rose (tf)

and ends SUCCEEDED, ABORTED (with a reason: timeout, nothing in view, target lost, stale camera,
joint limits, a motion that could not be done, not held) or CANCELLED. The caller -- the ROS
``grasp_supervisor`` node or the lock-step evaluation -- builds an
:class:`~fastorient.control.supervisor.types.Observation` from the robot interface whenever
something happens (a frame, a control tick), calls :meth:`GraspSupervisor.update` and hands the
:class:`~fastorient.control.supervisor.types.Command` to a
:class:`~fastorient.control.motion_executor.MotionExecutor`. Time is passed in, so both callers
make exactly the same decisions. The paper's scripted approach (35 -> 20 cm along the approach
line) is not part of the grasp: the evaluation does it before it starts one.

Discrete motions carry a sequence number ``Command.seq``; the executor starts a motion when it
sees a new ``seq`` and reports it in ``Observation.done_seq`` or ``failed_seq``. ``TWIST`` means
"move with this camera twist until the next command"; every other kind means hold still unless
a discrete motion is running.

Safety rules: a frame that is stale (older than ``stale_after``), repeated (same ``frame_seq``),
from the future, malformed or smaller than FastOrient's minimum (32x32) never produces motion; a camera stale for ``stale_timeout`` aborts;
every stage has a timeout and so has the whole grasp; joints near their limits abort.
"""
from __future__ import annotations

import math
from typing import Callable, Optional

import numpy as np

from fastorient.control import grasp_geometry
from fastorient.control.servo_stage import ServoStage, shows_last_twist
from fastorient.control.supervisor.config import SupervisorConfig
from fastorient.control.supervisor.grasp import GraspStages
from fastorient.control.supervisor.look import LookStages
from fastorient.control.supervisor.types import (Command, CommandKind, GraspResult, Observation, Stage,
                                                 TERMINAL, WORK_STAGES)
from fastorient.control.wrist import WristLimits, wrist_target
from fastorient.vision.evidence import MIN_FRAME_SIDE


def library_wrist_rule(gripper_angle: float, wrist_now: float, limits: WristLimits = WristLimits()) -> float:
    """wrist_3 target turning the fingers' closing axis (image x) onto ``gripper_angle``.

    The rules of :mod:`fastorient.control.wrist` (shortest turn modulo pi within the limits).

    Raises:
        ValueError: no equivalent target within the joint's limits, or invalid input.
    """
    command = wrist_target(wrist_now, gripper_angle, found=True, is_round=False, limits=limits)
    if command.reason in ("limits", "invalid"):
        raise ValueError(f"wrist rules: {command.reason}")
    return float(command.target)


class GraspSupervisor(LookStages, GraspStages):
    """ORIENT -> SERVO -> GRASP -> LIFT -> VERIFY as a pure step function.

    Args:
        config: :class:`SupervisorConfig` (None = defaults).
        detector: a :class:`fastorient.FastOrient` (``detect`` and ``estimate`` are used).
        wrist_rule: ``f(gripper_angle, wrist_now) -> wrist target`` (rad); None uses
            :func:`library_wrist_rule` within wrist_3's limits less ``config.wrist_margin``.
        servo_factory: ``f(intrinsics, desired_area_px, depth) -> VispMomentServo``-like; None
            builds one from the config.
    """

    def __init__(self, config: Optional[SupervisorConfig] = None, detector=None,
                 wrist_rule: Optional[Callable[..., float]] = None, servo_factory=None):
        if detector is None:
            from fastorient import FastOrient
            detector = FastOrient()
        self.config = config or SupervisorConfig()
        if self.config.n_frames < 1:
            raise ValueError(f"n_frames must be >= 1, got {self.config.n_frames}")
        self.servo_config = self.config.servo_config()
        self.detector = detector
        if wrist_rule is None:
            lo, hi = WristLimits().lower, WristLimits().upper
            if self.config.joint_lower is not None and self.config.joint_upper is not None:
                lo, hi = float(self.config.joint_lower[5]), float(self.config.joint_upper[5])
            m = self.config.wrist_margin
            limits = WristLimits(lo + m, hi - m)

            def wrist_rule(gripper_angle, wrist_now):
                return library_wrist_rule(gripper_angle, wrist_now, limits)
        self.wrist_rule = wrist_rule
        self.servo_factory = servo_factory
        self._reset()

    def _reset(self) -> None:
        """Forget any previous grasp (stage IDLE)."""
        self.stage = Stage.IDLE
        self.result: Optional[GraspResult] = None
        self.last_detection = None       # the newest Detection (for overlays and feedback)
        self.estimate = None             # the ORIENT Estimate (of the look decided on, not of one backed off from)
        self.servo_stage: Optional[ServoStage] = None
        self._seq = 0
        self._pending: Optional[Command] = None   # the discrete motion in progress
        self._sub = ""                   # sub-step inside a stage
        self._stage_t0 = 0.0
        self._t_last = None
        self._times: dict = {}
        self._looked: list = []          # the detections of the look in progress
        self._last_frame_seq = None
        self._last_fresh_t = None
        self._cancel_reason = None
        self._retried = False
        self._t0 = 0.0
        self._frame_wait = 0.0           # ORIENT time spent waiting for frames (not charged)
        self._search = None              # the look's search mask (the camera holds still)
        self._decided_on = None          # a finished look waiting for a camera pose
        self.refined_estimate = None     # the top-down second look's Estimate
        self._look_after = 0.0           # a look takes frames stamped after this
        self._depth = self.config.default_depth   # camera-to-object distance where ORIENT looks
        self._twist = None               # (last servo twist command, its time)
        self._twist_sent = None          # when the last new servo twist was sent
        self._lift_from = None           # camera z when LIFT started
        self._verify_t0 = None
        self._info = GraspResult(status=Stage.IDLE, success=False)

    # ------------------------------------------------------------------ public
    @property
    def done(self) -> bool:
        """The grasp has ended (``result`` is set)."""
        return self.stage in TERMINAL

    @property
    def wants_frame(self) -> bool:
        """Whether the next update will look at a camera frame (callers may skip rendering)."""
        return (self.stage == Stage.ORIENT and self._sub in ("", "refining")) or self.stage == Stage.SERVO

    def start(self, t: float) -> None:
        """Begin a grasp at time ``t`` (ORIENT, on what the camera sees now).

        Raises:
            RuntimeError: a grasp is running.
        """
        if self.stage not in (Stage.IDLE,) + TERMINAL:
            raise RuntimeError(f"a grasp is already running (stage {self.stage.value})")
        self._reset()
        self._t_last = self._t0 = self._last_fresh_t = self._look_after = float(t)
        self._enter(Stage.ORIENT, float(t))

    def cancel(self, reason: str = "cancelled") -> None:
        """Ask to stop; the next :meth:`update` returns STOP and ends CANCELLED."""
        if not self.done:
            self._cancel_reason = reason or "cancelled"

    def update(self, obs: Observation) -> Command:
        """One decision: look at ``obs`` and say what to do until the next update.

        Raises:
            RuntimeError: called before :meth:`start`.
            ValueError: time went backwards.
        """
        if self.stage == Stage.IDLE:
            raise RuntimeError("call start() first")
        if self.done:
            return self._stop("finished")
        t = float(obs.t)
        if self._t_last is not None and t < self._t_last - 1e-9:
            raise ValueError(f"time went backwards: {t} < {self._t_last}")
        if self.stage == Stage.ORIENT and self.wants_frame and self._t_last is not None:
            self._frame_wait += t - self._t_last   # the last update was waiting for a frame
        self._t_last = t
        if self._cancel_reason is not None:
            return self._finish(Stage.CANCELLED, t, self._cancel_reason)
        if self._pending is not None and obs.failed_seq == self._pending.seq:
            return self._finish(Stage.ABORTED, t, f"{self._pending.kind.value.lower()} could not be done "
                                "(joint limits, workspace or no progress)")
        limit = self._joint_limit_violation(obs.joint_positions)
        if limit:
            return self._finish(Stage.ABORTED, t, limit)
        total = self.config.total_timeout
        if total and t - self._t0 > total:
            return self._finish(Stage.ABORTED, t, f"timeout: the grasp took more than {total:g} s")
        timeout = self.config.timeouts.get(self.stage)
        elapsed = t - self._stage_t0 - (self._frame_wait if self.stage == Stage.ORIENT else 0.0)
        if timeout is not None and elapsed > timeout:
            if not (self.stage == Stage.SERVO and self.servo_stage is not None and self.servo_stage.good_enough()):
                return self._finish(Stage.ABORTED, t, f"timeout in {self.stage.value} after {timeout:g} s")
            return self._start_insert(obs, t)
        wanted = self.wants_frame
        frame = self._fresh_frame(obs, t)
        if frame is None and wanted and t - self._last_fresh_t > self.config.stale_timeout:
            return self._finish(Stage.ABORTED, t, f"camera stale for more than {self.config.stale_timeout:g} s")
        handler = {Stage.ORIENT: self._orient, Stage.SERVO: self._servo, Stage.GRASP: self._grasp,
                   Stage.LIFT: self._lift, Stage.VERIFY: self._verify}[self.stage]
        return handler(obs, frame, t)

    # ------------------------------------------------------------------ SERVO
    def _begin_servo(self, t):
        self._enter(Stage.SERVO, t)
        self.servo_stage = None
        self._twist = self._twist_sent = None
        return self._hold("servo: waiting for a frame taken after the motion")

    def _servo(self, obs, frame, t):
        if frame is not None and not shows_last_twist(obs.frame_stamp, self._twist_sent):
            frame = None   # taken before the last twist was sent: that twist is correcting it
        if frame is None:
            if self._twist is not None and t - self._twist[1] <= self.config.servo_twist_hold:
                return self._twist[0]   # keep moving between frames
            return self._hold("no fresh frame: holding still")
        if self.servo_stage is None:
            if obs.intrinsics is None:
                return self._finish(Stage.ABORTED, t, "no camera intrinsics for the servo")
            depth = self._depth if not self._info.top_down else self.config.pregrasp_height
            self.servo_stage = ServoStage(self.servo_config, obs.intrinsics, depth, self.servo_factory)
        det = self._detect(frame, self._search_mask(obs))
        self.last_detection = det
        step = self.servo_stage.step(det)
        s = self.servo_stage
        self._info.servo_iterations = s.steps
        self._info.servo_error = s.error
        self._info.servo_retargets = s.retargets
        if step.status in ("lost", "not converged"):
            return self._finish(Stage.ABORTED, t, step.message)
        if step.ok:
            self._info.servo_converged = step.status == "converged"
            return self._start_insert(obs, t)
        if step.status != "servoing":
            self._twist = None
            return self._hold(step.message)
        cmd = Command(CommandKind.TWIST, self.stage, self._seq, twist=step.twist, message=step.message)
        # Kept until servo_twist_hold after the frame was taken: a frame that arrives late (a
        # loaded machine) moves the arm for less time, so latency cannot make the loop overshoot.
        self._twist = (cmd, obs.frame_stamp if obs.frame_stamp is not None else t)
        self._twist_sent = t
        return cmd

    # ------------------------------------------------------------------ helpers
    def _detect(self, frame, search):
        if search is None:
            return self.detector.detect(frame)
        return self.detector.detect(frame, search_mask=search)

    def _search_mask(self, obs):
        """Where the target may be in this frame: rays meeting the table within reach (or None)."""
        cfg = self.config
        if not cfg.target_max_range or obs.intrinsics is None or obs.camera_position is None \
                or obs.camera_rotation is None or obs.surface_z is None:
            return None
        mask = grasp_geometry.reachable_surface_mask(obs.intrinsics, obs.camera_position, obs.camera_rotation,
                                                     obs.surface_z, cfg.target_max_range)
        return None if mask.all() else mask

    def _fresh_frame(self, obs, t):
        """The frame if it is new, recent and well-formed; else None (never motion from it)."""
        rgb = obs.rgb
        if rgb is None or obs.frame_seq is None:
            return None
        if self._last_frame_seq is not None and obs.frame_seq <= self._last_frame_seq:
            return None
        stamp = obs.frame_stamp if obs.frame_stamp is not None else t
        if not math.isfinite(stamp) or t - stamp > self.config.stale_after or stamp > t + 1e-6:
            return None
        if not (isinstance(rgb, np.ndarray) and rgb.dtype == np.uint8 and rgb.ndim == 3
                and rgb.shape[2] == 3 and min(rgb.shape[:2]) >= MIN_FRAME_SIDE):
            return None
        if obs.intrinsics is not None and (rgb.shape[1], rgb.shape[0]) != (obs.intrinsics.width,
                                                                             obs.intrinsics.height):
            return None
        self._last_frame_seq = obs.frame_seq
        self._last_fresh_t = t
        return rgb

    def _joint_limit_violation(self, q):
        cfg = self.config
        if q is None or cfg.joint_lower is None or cfg.joint_upper is None:
            return ""
        q = np.asarray(q, dtype=float)
        lower = np.asarray(cfg.joint_lower, dtype=float) + cfg.joint_margin
        upper = np.asarray(cfg.joint_upper, dtype=float) - cfg.joint_margin
        bad = np.flatnonzero((q < lower) | (q > upper) | ~np.isfinite(q))
        if bad.size:
            return f"joint limits: joint {int(bad[0]) + 1} at {q[bad[0]]:.3f} rad"
        return ""

    def _motion_done(self, obs):
        return self._pending is None or obs.done_seq >= self._pending.seq

    def _motion(self, kind, **kwargs):
        self._seq += 1
        cmd = Command(kind, self.stage, self._seq, **kwargs)
        self._pending = cmd
        return cmd

    def _move(self, kind, position, rotation, speed, message):
        """A Cartesian move of the camera to a world pose."""
        return self._motion(kind, position=np.asarray(position, dtype=float),
                            rotation=np.asarray(rotation, dtype=float), speed=float(speed), message=message)

    def _hold(self, message):
        return Command(CommandKind.HOLD, self.stage, self._seq, message=message)

    def _stop(self, message):
        return Command(CommandKind.STOP, self.stage, self._seq, message=message)

    def _enter(self, stage, t):
        if self.stage in WORK_STAGES:
            self._times[self.stage.value] = self._times.get(self.stage.value, 0.0) + (t - self._stage_t0)
        self.stage = stage
        self._stage_t0 = t
        self._sub = ""

    def _finish(self, status, t, reason):
        failed = None if status == Stage.SUCCEEDED else self.stage
        self._enter(status, t)
        info = self._info
        info.status = status
        info.success = status == Stage.SUCCEEDED
        info.reason = reason
        info.failed_stage = failed
        info.stage_times = dict(self._times)
        self.result = info
        self._pending = None
        return self._stop(reason or "succeeded")


__all__ = ["GraspSupervisor", "library_wrist_rule"]
