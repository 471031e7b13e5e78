"""The grasp supervisor's configuration: every knob, one default each.

The ROS node maps each scalar field onto a private parameter of the same name
(:mod:`fastorient.ros.supervisor_params`); the servo's defaults are
:class:`~fastorient.control.servo_stage.ServoConfig`'s, the only ones in the project.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

from fastorient.control.servo_stage import ServoConfig
from fastorient.control.supervisor.types import Stage

_SERVO = ServoConfig()


@dataclass
class SupervisorConfig:
    """Every knob of the supervisor.

    Attributes:
        n_frames: ORIENT frames for the median (the paper: 15).
        retry_backoff: when ORIENT finds nothing (the object too close, cut by the image border)
            or an object too long to fit once turned (major axis over ``servo_fit`` of the short
            image side), back the camera off this far along its optical axis once and look again
            (m); 0 = no retry.
        object_centre_height: the height of a lying object's centre above the table (m): with the
            table plane it turns the target's image centroid into its distance at ORIENT.
        level_tilt: a camera tilted more than this from straight down (rad) measures the distance
            from where the object stands on the table (its lowest image point), not from its
            centroid's ray, which meets the table far behind a tall object seen from the side.
        default_depth: the camera-to-object distance assumed when the camera pose or the table
            height is unknown (m).
        grasp_depth: camera-to-object-centre distance at which the fingers close (m): the TCP
            between the finger pads is 5.5 cm in front of the wrist camera.
        table_margin: the gripper keeps this clearance above the table in the final approach (m).
        pregrasp_speed, insert_speed, lift_speed: top speeds of the Cartesian moves (m/s).
        lift_height: LIFT travel (m).
        lift_success: share of ``lift_height`` the camera must have risen (tf) in VERIFY.
        hold_min_gap: the gripper holds the object when it stalled at a gap wider than this (m).
        verify_time: VERIFY watches the hold this long (s).
        servo_gain, servo_max_linear, servo_max_angular, servo_position_tolerance,
            servo_settle_steps, servo_min_steps, servo_max_steps, servo_accept_error, lost_frames,
            servo_min_depth, servo_max_depth, servo_fit, servo_switch_ratio, servo_border: the
            SERVO stage's (:class:`~fastorient.control.servo_stage.ServoConfig`, same defaults).
        servo_twist_hold: between camera frames the last servo twist is kept until this long
            after its frame was taken (s), then the arm holds still until a new frame comes: a
            late frame moves the arm for less time. A servo step is taken only on a frame taken
            after the last twist was sent, so a camera with latency slows the servo down
            instead of making it overshoot.
        stale_after: a frame older than this is stale (s).
        stale_timeout: no fresh frame for this long aborts (s).
        timeouts: stage -> seconds. ORIENT's clock stops while it waits for camera frames (a
            slow camera is the stale-camera abort's and ``total_timeout``'s business).
        total_timeout: the whole grasp's limit (s); 0 = none.
        target_max_range: the target must have a pixel whose ray meets the table within this
            horizontal distance of the camera (m): what lies beyond (a wall, a monitor, the far
            end of a desk, clutter behind the object in a side view) is not the object the user
            brought the camera to -- the paper's approach starts 35 cm from it; 0 = anywhere.
        refine_frames: after a tilted view's top-down pre-grasp, look again with this many frames
            from straight above and correct the wrist; 0 = no second look.
        wrist_tolerance: a wrist rotation within this is skipped (rad).
        centre_before_turn: before the wrist turns in place, move the camera across its optical
            axis until the object is on it, when the disc that the object sweeps about the image
            centre as the view turns (its centroid's distance from the centre plus half its major
            axis) is wider than ``servo_fit`` of half the image's short side: turned, an object
            off the centre would cross the border, where FastOrient's improved mode learns the
            background, and SERVO would start with the target cut.
        wrist_margin: wrist targets stay this far inside wrist_3's limits (rad), beyond the arm
            bridge's joint_margin (0.1 rad), within which it would refuse them.
        top_tilt: a camera tilted more than this from straight down (rad) takes the grasp from
            a top-down pre-grasp pose instead of turning the wrist in place.
        pregrasp_height: camera height above the object's centre at the pre-grasp (m).
        robot_xy: the arm's base (world x, y): the pre-grasp's image y points toward it.
        joint_lower, joint_upper: arm joint limits (rad, six each) or None to skip the check.
        joint_margin: abort when a joint comes this close to a limit (rad).
    """

    n_frames: int = 15
    retry_backoff: float = 0.10
    object_centre_height: float = 0.02
    level_tilt: float = math.radians(60.0)
    default_depth: float = 0.25
    grasp_depth: float = 0.055
    table_margin: float = 0.002
    pregrasp_speed: float = 0.20
    insert_speed: float = 0.15
    lift_speed: float = 0.10
    lift_height: float = 0.10
    lift_success: float = 0.8
    hold_min_gap: float = 0.002
    verify_time: float = 0.5
    servo_gain: float = _SERVO.gain
    servo_max_linear: float = _SERVO.max_linear
    servo_max_angular: float = _SERVO.max_angular
    servo_position_tolerance: float = _SERVO.position_tolerance
    servo_settle_steps: int = _SERVO.settle_steps
    servo_min_steps: int = _SERVO.min_steps
    servo_max_steps: int = _SERVO.max_steps
    servo_accept_error: float = _SERVO.accept_error
    lost_frames: int = _SERVO.lost_frames
    servo_min_depth: float = _SERVO.min_depth
    servo_max_depth: float = _SERVO.max_depth
    servo_fit: float = _SERVO.fit
    servo_switch_ratio: float = _SERVO.switch_ratio
    servo_border: float = _SERVO.border
    servo_twist_hold: float = 0.2
    stale_after: float = 0.5
    stale_timeout: float = 2.0
    timeouts: dict = field(default_factory=lambda: {
        Stage.ORIENT: 15.0, Stage.SERVO: 20.0, Stage.GRASP: 15.0, Stage.LIFT: 10.0, Stage.VERIFY: 3.0})
    total_timeout: float = 60.0
    target_max_range: float = 0.45
    refine_frames: int = 5
    wrist_tolerance: float = math.radians(0.5)
    centre_before_turn: bool = True
    wrist_margin: float = 0.2
    top_tilt: float = math.radians(15.0)
    pregrasp_height: float = 0.28
    robot_xy: tuple = (0.0, 0.0)
    joint_lower: Optional[tuple] = None
    joint_upper: Optional[tuple] = None
    joint_margin: float = math.radians(1.0)

    def servo_config(self) -> ServoConfig:
        """The SERVO stage's :class:`ServoConfig` from the ``servo_*`` fields."""
        return ServoConfig(gain=self.servo_gain, max_linear=self.servo_max_linear,
                           max_angular=self.servo_max_angular,
                           position_tolerance=self.servo_position_tolerance,
                           settle_steps=self.servo_settle_steps, min_steps=self.servo_min_steps,
                           max_steps=self.servo_max_steps, accept_error=self.servo_accept_error,
                           lost_frames=self.lost_frames, min_depth=self.servo_min_depth,
                           max_depth=self.servo_max_depth, fit=self.servo_fit,
                           switch_ratio=self.servo_switch_ratio, border=self.servo_border)


__all__ = ["SupervisorConfig"]
