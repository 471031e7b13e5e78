"""teleop_node: joystick (and gaze) -> camera motion and automatic grasps.

The user says where the camera goes and when to grasp; the wrist is never the user's: the
published twists have no rotation, and a grasp request sends a goal to the grasp supervisor
(FastOrient measures the object and turns the wrist).

Subscribes:

- ``joy`` (sensor_msgs/Joy), e.g. from fastorient's ``joy_node``;
- ``gaze`` (geometry_msgs/PointStamped, only with ``~use_gaze``): ``point.x, point.y`` = the
  gaze on the wrist-camera image, normalised to [0, 1] (u right, v down) or pixels
  (``~gaze_units``); NaN or off-image = no gaze;
- ``camera_info`` (sensor_msgs/CameraInfo, only with ``~use_gaze``): the image size, for pixel
  gaze and the aspect ratio.

Publishes:

- ``camera_twist`` (geometry_msgs/TwistStamped, frame ``~frame_id``; camera frame: x right,
  y down, z forward): while the deadman is held (or the gaze is off-centre), on every Joy
  message and at ``~publish_rate``; one zero twist when that stops (released deadman, stale
  Joy older than ``~timeout``, invalid gaze) and before a grasp starts; nothing while a grasp
  runs (the supervisor owns the arm);
- ``~state`` (std_msgs/String, latched): ``idle``, ``moving:joystick``, ``moving:gaze``,
  ``grasping``, ``grasping:<stage>``, or ``done:<success|aborted>:<stage>``.

Action client: ``~grasp_action`` (fastorient/GraspAction, default ``grasp``): the grasp button
(rising edge) or a gaze dwell sends a goal with ``~grasp_timeout``; the cancel button cancels it.

Parameters (private; see config/teleop_joy.yaml): ``~axis_linear/{x,y,z}``,
``~scale_linear/{x,y,z}``, ``~scale_linear_turbo/{x,y,z}``, ``~enable_button``,
``~enable_turbo_button``, ``~require_enable_button``, ``~grasp_button``, ``~cancel_button``,
``~deadzone``, ``~timeout``, ``~max_speed``, ``~publish_rate``, ``~frame_id``,
``~grasp_action``, ``~grasp_timeout``, ``~use_gaze``, ``~gaze_units``, ``~gaze_gain``,
``~gaze_max_speed``, ``~gaze_center_radius``, ``~gaze_approach_speed``,
``~gaze_dwell_radius``, ``~gaze_dwell_time``, ``~gaze_timeout``.
"""
import collections
import dataclasses
import threading
from collections.abc import Mapping

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PointStamped, TwistStamped
from sensor_msgs.msg import CameraInfo, Joy
from std_msgs.msg import String

from fastorient.msg import GraspAction, GraspGoal
from fastorient.ros.node_params import Param, convert, non_negative, one_of, positive, read_params
from fastorient.teleop.arbiter import TeleopArbiter
from fastorient.teleop.gaze import GazeConfig, GazeController
from fastorient.teleop.joystick import JoystickConfig, JoystickMapper

GAZE_PARAMS = {f.name: "gaze_" + f.name for f in dataclasses.fields(GazeConfig)}


#: teleop_node's own parameters (the joystick's and the gaze's come from their configs).
PARAMS = {
    "publish_rate": Param(20.0, float, positive, "[Hz] camera_twist while moving"),
    "frame_id": Param("", str, doc="frame_id of camera_twist ('' = the camera frame)"),
    "grasp_action": Param("grasp", str, doc="the grasp supervisor's action"),
    "grasp_timeout": Param(0.0, float, non_negative, "[s] the goal's timeout; 0 = the supervisor's"),
    "use_gaze": Param(False, bool, doc="also steer by gaze (dwell = grasp)"),
    "gaze_units": Param("normalized", str, one_of("normalized", "pixels"), "normalized or pixels"),
}


def _config_from(cls, names, get):
    """A ``cls`` dataclass from ``~<names[field]>`` parameters, each checked by node_params."""
    d = cls()
    values = {}
    for f in dataclasses.fields(cls):
        default = getattr(d, f.name)
        kind = dict if isinstance(default, Mapping) else type(default)
        value = convert(names[f.name], Param(dict(default) if kind is dict else default, kind),
                        get("~" + names[f.name], dict(default) if kind is dict else default))
        if kind is dict:
            cast = type(next(iter(default.values())))
            try:
                value = {str(k): cast(v) for k, v in value.items()}
            except (TypeError, ValueError):
                raise ValueError(f"~{names[f.name]} must map x, y, z to numbers, got {value!r}") from None
        values[f.name] = value
    return cls(**values)


def joystick_config_from_params():
    """JoystickConfig from the private parameters (defaults: JoystickConfig's; teleop_twist_joy's names)."""
    return _config_from(JoystickConfig, {f.name: f.name for f in dataclasses.fields(JoystickConfig)}, rospy.get_param)


def gaze_config_from_params():
    """GazeConfig from the ``~gaze_*`` private parameters."""
    return _config_from(GazeConfig, GAZE_PARAMS, rospy.get_param)


class TeleopNode:
    """Reads the parameters, wires the topics and the grasp action client.

    Raises:
        ValueError: an invalid parameter (the message names it).
    """

    def __init__(self):
        self.joy_config = joystick_config_from_params()
        cfg = read_params(PARAMS, rospy.get_param)
        self.publish_rate, self.frame_id = cfg["publish_rate"], cfg["frame_id"]
        self.grasp_action, self.grasp_timeout = cfg["grasp_action"], cfg["grasp_timeout"]
        self.use_gaze, self.gaze_units = cfg["use_gaze"], cfg["gaze_units"]
        self.gaze_config = gaze_config_from_params() if self.use_gaze else None

        self._lock = threading.RLock()
        self.mapper = JoystickMapper(self.joy_config)
        self.gaze = GazeController(self.gaze_config) if self.use_gaze else None
        self.image_size = None
        self.arbiter = TeleopArbiter()
        self._state = None
        # actionlib calls done/feedback callbacks holding its own locks, and send_goal/cancel
        # take them: the callbacks only queue events (deque.append is thread-safe), which the
        # input and timer callbacks handle under self._lock -- no lock-order deadlock.
        self._events = collections.deque()

        c = self.joy_config
        rospy.loginfo(
            "teleop_node: axis_linear=%s scale_linear=%s scale_linear_turbo=%s enable_button=%d "
            "enable_turbo_button=%d require_enable_button=%s grasp_button=%d cancel_button=%d "
            "deadzone=%.3f timeout=%.2f s max_speed=%.3f m/s publish_rate=%.1f Hz frame_id=%r "
            "grasp_action=%s grasp_timeout=%.1f s use_gaze=%s", c.axis_linear, c.scale_linear,
            c.scale_linear_turbo, c.enable_button, c.enable_turbo_button, c.require_enable_button,
            c.grasp_button, c.cancel_button, c.deadzone, c.timeout, c.max_speed, self.publish_rate,
            self.frame_id, rospy.resolve_name(self.grasp_action), self.grasp_timeout, self.use_gaze)
        if self.use_gaze:
            rospy.loginfo("teleop_node: gaze units=%s %s", self.gaze_units,
                          dataclasses.asdict(self.gaze_config))

        self.twist_pub = rospy.Publisher("camera_twist", TwistStamped, queue_size=10)
        self.state_pub = rospy.Publisher("~state", String, queue_size=1, latch=True)
        self.client = actionlib.SimpleActionClient(self.grasp_action, GraspAction)
        self._set_state("idle")
        rospy.Subscriber("joy", Joy, self.on_joy, queue_size=10)
        if self.use_gaze:
            rospy.Subscriber("gaze", PointStamped, self.on_gaze, queue_size=10)
            rospy.Subscriber("camera_info", CameraInfo, self.on_camera_info, queue_size=1)
        self.timer = rospy.Timer(rospy.Duration(1.0 / self.publish_rate), self.on_timer)

    # ----------------------------------------------------------------------------- inputs
    def _too_old(self, header, timeout, what):
        if header.stamp.is_zero():
            return False
        age = (rospy.Time.now() - header.stamp).to_sec()
        if age > timeout:
            rospy.logwarn_throttle(2.0, "teleop_node: ignoring %s stamped %.2f s ago (timeout %.2f s)",
                                   what, age, timeout)
            return True
        return False

    def on_joy(self, msg):
        if self._too_old(msg.header, self.joy_config.timeout, "Joy"):
            return
        with self._lock:
            self._drain_events()
            t = rospy.get_time()
            cmd = self.mapper.update(msg.axes, msg.buttons, t)
            if cmd.problem:
                rospy.logwarn_throttle(2.0, "teleop_node: malformed Joy (%s): no motion", cmd.problem)
            self._act(self.arbiter.step(cmd, self.gaze.command(t) if self.gaze else None))

    def on_camera_info(self, msg):
        if msg.width > 0 and msg.height > 0:
            with self._lock:
                if self.image_size != (msg.width, msg.height):
                    self.image_size = (msg.width, msg.height)
                    self.gaze.aspect = msg.width / float(msg.height)

    def on_gaze(self, msg):
        if self._too_old(msg.header, self.gaze_config.timeout, "gaze"):
            return
        with self._lock:
            t = rospy.get_time()
            size = {}
            if self.gaze_units == "pixels":
                if self.image_size is None:
                    rospy.logwarn_throttle(5.0, "teleop_node: pixel gaze needs camera_info for the "
                                           "image size; none yet: no gaze motion")
                    return
                size = {"width": self.image_size[0], "height": self.image_size[1]}
            self._drain_events()
            cmd = self.gaze.update(msg.point.x, msg.point.y, t, **size)
            if cmd.problem:
                rospy.logdebug_throttle(2.0, "teleop_node: gaze ignored: %s", cmd.problem)
            self._act(self.arbiter.step(self.mapper.command(t), cmd))

    def on_timer(self, _event):
        with self._lock:
            self._drain_events()
            if self.arbiter.grasp_active and self.client.get_state() == GoalStatus.LOST:
                rospy.logerr("teleop_node: the grasp goal was lost (action server gone?)")
                self._grasp_done(GoalStatus.LOST, None)
            t = rospy.get_time()
            self._act(self.arbiter.step(self.mapper.command(t), self.gaze.command(t) if self.gaze else None))

    # ---------------------------------------------------------------------------- outputs
    def _set_state(self, state):
        if state != self._state:
            self._state = state
            self.state_pub.publish(String(data=state))

    def _publish_twist(self, linear):
        msg = TwistStamped()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.frame_id
        msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z = linear
        self.twist_pub.publish(msg)   # angular stays zero: the wrist is FastOrient's

    def _act(self, decision):
        if decision.twist is not None:
            self._publish_twist(decision.twist)
        if decision.start_grasp:
            self._start_grasp()
        elif decision.cancel_grasp:
            rospy.loginfo("teleop_node: cancel pressed: cancelling the grasp")
            self.client.cancel_goal()
        if not self.arbiter.grasp_active:
            if decision.source in ("joystick", "gaze"):
                self._set_state("moving:" + decision.source)
            elif decision.source == "stop" or self._state.startswith("moving"):
                self._set_state("idle")

    def _start_grasp(self):
        if not self.client.wait_for_server(rospy.Duration(0.2)):
            rospy.logerr("teleop_node: grasp requested but no action server on %s "
                         "(is grasp_supervisor running?)", rospy.resolve_name(self.grasp_action))
            self.arbiter.grasp_finished()
            self._set_state("idle")
            return
        if self.gaze:
            self.gaze.reset()
        rospy.loginfo("teleop_node: grasp requested: sending a goal to %s",
                      rospy.resolve_name(self.grasp_action))
        self._set_state("grasping")
        self.client.send_goal(GraspGoal(timeout=self.grasp_timeout), done_cb=self._on_done,
                              feedback_cb=self._on_feedback)

    def _on_feedback(self, feedback):
        self._events.append(("feedback", feedback.stage, None))

    def _on_done(self, status, result):
        self._events.append(("done", status, result))

    def _drain_events(self):
        while self._events:
            kind, value, result = self._events.popleft()
            if kind == "feedback":
                if self.arbiter.grasp_active:
                    self._set_state("grasping:" + value)
            else:
                self._grasp_done(value, result)

    def _grasp_done(self, status, result):
        if not self.arbiter.grasp_active:
            return
        names = {GoalStatus.SUCCEEDED: "succeeded", GoalStatus.ABORTED: "aborted",
                 GoalStatus.PREEMPTED: "cancelled", GoalStatus.RECALLED: "cancelled",
                 GoalStatus.REJECTED: "rejected", GoalStatus.LOST: "lost"}
        outcome = names.get(status, f"status {status}")
        if result is not None:
            rospy.loginfo("teleop_node: grasp %s at %s (success=%s): %s", outcome, result.stage,
                          result.success, result.message)
        else:
            rospy.loginfo("teleop_node: grasp %s", outcome)
        self.arbiter.grasp_finished()
        if self.gaze:
            self.gaze.reset()
        self._set_state(f"done:{outcome}:{result.stage if result is not None else ''}")


def main():
    rospy.init_node("teleop_node")
    try:
        TeleopNode()
    except ValueError as err:
        rospy.logfatal("teleop_node: %s", err)
        raise SystemExit(1) from err
    rospy.spin()
