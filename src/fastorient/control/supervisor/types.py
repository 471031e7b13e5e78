"""What goes into and comes out of the grasp supervisor: stages, observations, commands, results.

The supervisor (:mod:`fastorient.control.supervisor.machine`) is a pure step function: the caller
builds an :class:`Observation` from the robot interface (camera frames, joint states, the camera
pose from tf, the gripper action's result), calls ``update`` and carries out the :class:`Command`
(:mod:`fastorient.control.motion_executor` turns it into camera twists, a wrist target and
gripper goals). Nothing here knows about a simulator.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from fastorient.control.intrinsics import Intrinsics


class Stage(str, enum.Enum):
    """Supervisor stages; the last three are terminal."""

    IDLE = "IDLE"
    ORIENT = "ORIENT"
    SERVO = "SERVO"
    GRASP = "GRASP"
    LIFT = "LIFT"
    VERIFY = "VERIFY"
    SUCCEEDED = "SUCCEEDED"
    ABORTED = "ABORTED"
    CANCELLED = "CANCELLED"


TERMINAL = (Stage.SUCCEEDED, Stage.ABORTED, Stage.CANCELLED)
#: The working stages in order (the keys of ``GraspResult.stage_times``).
WORK_STAGES = (Stage.ORIENT, Stage.SERVO, Stage.GRASP, Stage.LIFT, Stage.VERIFY)


class CommandKind(str, enum.Enum):
    """What the executor should do.

    HOLD: keep still (stop any twist); nothing new to start.
    BACKOFF, PREGRASP, CENTRE, INSERT, LIFT: Cartesian moves of the camera in a straight line
        to the world pose ``Command.position`` / ``Command.rotation`` at up to ``Command.speed``
        (back off along the optical axis to look again; the top-down pre-grasp after a tilted
        view; across the optical axis to put the object on it before the wrist turns; the final
        approach along the optical axis; straight up with the object).
    ROTATE_WRIST: turn wrist_3 to ``Command.wrist_angle`` (rad).
    TWIST: move with the camera twist ``Command.twist`` until the next command.
    CLOSE_GRIPPER / OPEN_GRIPPER: close (force-limited) / open the fingers.
    STOP: stop everything now (cancel, abort); the supervisor is done.
    """

    HOLD = "HOLD"
    BACKOFF = "BACKOFF"
    PREGRASP = "PREGRASP"
    CENTRE = "CENTRE"
    ROTATE_WRIST = "ROTATE_WRIST"
    TWIST = "TWIST"
    INSERT = "INSERT"
    CLOSE_GRIPPER = "CLOSE_GRIPPER"
    OPEN_GRIPPER = "OPEN_GRIPPER"
    LIFT = "LIFT"
    STOP = "STOP"


#: Kinds that move the camera in a straight line to ``Command.position`` / ``rotation``.
CARTESIAN_KINDS = (CommandKind.BACKOFF, CommandKind.PREGRASP, CommandKind.CENTRE, CommandKind.INSERT,
                   CommandKind.LIFT)
#: The kinds that start a discrete motion (carry a new ``seq``).
MOTION_KINDS = CARTESIAN_KINDS + (CommandKind.ROTATE_WRIST, CommandKind.CLOSE_GRIPPER,
                                  CommandKind.OPEN_GRIPPER)


@dataclass(frozen=True)
class GripperState:
    """The result of the last gripper goal (control_msgs/GripperCommandResult's fields).

    Attributes:
        position: the gap between the fingers (m).
        effort: the effort exerted (N).
        stalled: the fingers stopped before the goal (closing on an object: it is held).
        reached_goal: the gap reached the goal.
        seq: the supervisor's ``Command.seq`` of that goal (-1 unknown).
    """

    position: float
    effort: float = 0.0
    stalled: bool = False
    reached_goal: bool = False
    seq: int = -1


@dataclass
class Observation:
    """Everything the supervisor may look at, at time ``t``. Unknown fields stay None.

    Attributes:
        t: monotonic time of this update (s); must not go backwards.
        rgb: the newest wrist-camera frame (HxWx3 uint8 RGB) or None.
        frame_seq: increasing id of ``rgb`` (a repeated id is not a new frame).
        frame_stamp: capture time of ``rgb`` on the same clock as ``t`` (s).
        intrinsics: the camera's :class:`Intrinsics` (needed from SERVO on).
        wrist_angle: measured wrist_3 angle (rad).
        joint_positions: the six arm joint angles (rad), checked against the limits.
        camera_position: world position of the camera's optical centre (m), from tf.
        camera_rotation: world-from-camera 3x3 rotation (optical frame), from tf.
        surface_z: height of the supporting table (m, world): a parameter of the set-up.
        done_seq: ``seq`` of the last discrete motion the executor finished.
        failed_seq: ``seq`` of the last discrete motion the executor could not do.
        gripper: the last gripper goal's result (:class:`GripperState`) or None.
        gripper_opening: the gap between the fingers now (m; from joint_states), or None.
    """

    t: float
    rgb: Optional[np.ndarray] = None
    frame_seq: Optional[int] = None
    frame_stamp: Optional[float] = None
    intrinsics: Optional[Intrinsics] = None
    wrist_angle: Optional[float] = None
    joint_positions: Optional[tuple] = None
    camera_position: Optional[np.ndarray] = None
    camera_rotation: Optional[np.ndarray] = None
    surface_z: Optional[float] = None
    done_seq: int = -1
    failed_seq: int = -1
    gripper: Optional[GripperState] = None
    gripper_opening: Optional[float] = None


@dataclass(frozen=True)
class Command:
    """What to do until the next update.

    Attributes:
        kind: a :class:`CommandKind`.
        stage: the stage that issued it.
        seq: sequence number of a discrete motion (kinds in :data:`MOTION_KINDS`); a HOLD or
            TWIST repeats the last one. The executor starts a motion once per new ``seq``.
        wrist_angle: ROTATE_WRIST target (rad).
        twist: TWIST camera twist (vx, vy, vz, wx, wy, wz), camera frame (ViSP: z forward,
            x right, y down), m/s and rad/s; zeros for any other kind.
        position: a Cartesian move's camera position (world, m).
        rotation: a Cartesian move's camera rotation (world-from-camera 3x3).
        speed: a Cartesian move's top linear speed (m/s).
        message: a human-readable note (why it holds, why it stopped).
    """

    kind: CommandKind
    stage: Stage
    seq: int = 0
    wrist_angle: float = float("nan")
    twist: np.ndarray = field(default_factory=lambda: np.zeros(6))
    position: Optional[np.ndarray] = None
    rotation: Optional[np.ndarray] = None
    speed: float = 0.0
    message: str = ""

    @property
    def moves(self) -> bool:
        """True when executing this command can move the arm or fingers."""
        if self.kind == CommandKind.TWIST:
            return bool(np.any(self.twist != 0))
        return self.kind in MOTION_KINDS


@dataclass
class GraspResult:
    """The outcome of one grasp.

    Attributes:
        status: SUCCEEDED, ABORTED or CANCELLED.
        success: the gripper holds the object after the lift (from the gripper's own state).
        reason: why it ended (empty when it succeeded).
        failed_stage: the stage it was in when it aborted/cancelled (None on success).
        stage_times: stage name -> seconds spent in it (stages reached only).
        found: FastOrient found the target in ORIENT.
        object_angle: the estimated long-axis angle in the image (rad), NaN if not found.
        gripper_angle: the estimated gripper angle (rad), NaN if not found.
        spread: the spread of the per-frame angles (rad).
        n_found: ORIENT frames with a target.
        is_round: the estimate judged the object round (no wrist rotation).
        look_depth: the camera-to-object distance at ORIENT (m), from the table plane.
        wrist_start: wrist_3 when ORIENT looked (rad).
        wrist_target: wrist_3 target chosen in ORIENT (rad; = wrist_start when not rotated).
        wrist_rotation: wrist_target - wrist_start (rad): the turn the wrist rules chose.
        top_down: the grasp axis was carried to a top-down pre-grasp (tilted view) instead
            of turning the wrist in place.
        servo_iterations: servo steps taken.
        servo_converged: the servo reached its tolerances.
        servo_error: the last servo feature-error norm.
        insert_distance: the blind final approach (m).
        lift_height: how far the camera rose in LIFT (m, from tf), NaN if unknown.
        held: the gripper stalled on the object before closing fully and still held it at VERIFY.
        grip_width: the finger gap on the object when the gripper stalled (m), NaN if not.
        refined: the top-down second look (after a tilted view) found the target.
        refined_object_angle: its long-axis angle in the top-down image (rad), NaN if none.
        refine_rotation: the wrist correction it made (rad).
        servo_retargets: times the servo's goal was set anew for another region.
    """

    status: Stage
    success: bool
    reason: str = ""
    failed_stage: Optional[Stage] = None
    stage_times: dict = field(default_factory=dict)
    found: bool = False
    object_angle: float = float("nan")
    gripper_angle: float = float("nan")
    spread: float = float("nan")
    n_found: int = 0
    is_round: bool = False
    look_depth: float = float("nan")
    wrist_start: float = float("nan")
    wrist_target: float = float("nan")
    wrist_rotation: float = 0.0
    top_down: bool = False
    servo_iterations: int = 0
    servo_converged: bool = False
    servo_error: float = float("nan")
    insert_distance: float = 0.0
    lift_height: float = float("nan")
    held: bool = False
    grip_width: float = float("nan")
    refined: bool = False
    refined_object_angle: float = float("nan")
    refine_rotation: float = 0.0
    servo_retargets: int = 0
