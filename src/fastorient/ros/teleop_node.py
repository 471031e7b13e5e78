"""teleop_node: joystick, keyboard (and gaze) -> camera motion, automatic-wrist toggle, grasps.

The user says where the camera goes and when to grasp. The wrist is automatic: auto_wrist_node
turns it to the object in view, toggled by this node's ``auto_wrist/enable``; with automatic
wrist control off, the pad's two wrist buttons turn it about the optical axis. A grasp request
sends a goal to the grasp supervisor, which grasps the object in view from where the camera is.
Every input arrives as sensor_msgs/Joy -- gamepads through joy_node, the keyboard through
keyboard_teleop with its own pad layout -- so all take one path (config/pads/*.yaml).

Subscribes:

- ``joy`` (sensor_msgs/Joy): a message whose lengths differ from ``~axes_count`` /
  ``~buttons_count`` (when > 0), with non-finite axes or buttons other than 0/1, is rejected
  (warning, no motion, no button edges); one stamped older than ``~timeout`` is ignored;
- ``orientation`` (fastorient/Orientation): FastOrient's result on the wrist camera (remap to
  /fastorient/orientation); the grasp button works only while the newest one found an object
  and arrived at most ``~grasp_view_timeout`` s ago;
- ``gaze`` (geometry_msgs/PointStamped, only with ``~use_gaze``): ``point.x, point.y`` = the
  gaze on the wrist-camera image, normalised to [0, 1] (u right, v down) or pixels
  (``~gaze_units``); NaN or off-image = no gaze;
- ``camera_info`` (sensor_msgs/CameraInfo, only with ``~use_gaze``): the image size, for pixel
  gaze and the aspect ratio.

Publishes:

- ``camera_twist`` (geometry_msgs/TwistStamped, frame ``~frame_id``; camera frame: x right,
  y down, z forward): while the deadman is held (or the gaze is off-centre), on every Joy
  message and at ``~publish_rate``; one zero twist when that stops (released deadman, a Joy
  stream silent for ``~timeout`` -- checked at ``~check_rate``, so the zero follows the last Joy
  within ``timeout + 1/check_rate`` -- invalid gaze) and before a grasp starts; nothing while a
  grasp runs (the supervisor owns the arm). The rotation is zero except, with automatic wrist
  control off, ``angular.z`` = the wrist buttons' rate (``~scale_wrist`` rad/s about the optical
  axis; + = the scene turns counter-clockwise in the image);
- ``auto_wrist/enable`` (std_msgs/Bool, latched): automatic wrist control on/off, at start
  (``~auto_wrist``) and on every press of ``~auto_wrist_button``;
- ``~state`` (std_msgs/String, latched): ``idle``, ``moving:joystick``, ``moving:gaze``,
  ``refused:nothing in view``, ``grasping``, ``grasping:<stage>``, or
  ``done:<outcome>:<stage>``.

Action client: ``~grasp_action`` (fastorient/GraspAction, default ``grasp``): the grasp button
(rising edge) or a gaze dwell sends a goal with ``~grasp_timeout`` -- with nothing in view it
is refused (logged; no twist, no goal); the cancel button cancels it at once.

Parameters (private; config/teleop_joy.yaml has the common ones, config/pads/<pad>.yaml the
layout): ``~axis_linear/{x,y,z}``, ``~scale_linear/{x,y,z}``, ``~scale_linear_turbo/{x,y,z}``,
``~enable_button``, ``~enable_turbo_button``, ``~require_enable_button``, ``~grasp_button``,
``~cancel_button``, ``~auto_wrist_button``, ``~wrist_ccw_button``, ``~wrist_cw_button``,
``~scale_wrist``, ``~axes_count``, ``~buttons_count``, ``~deadzone``, ``~timeout``,
``~max_speed``, ``~publish_rate``, ``~check_rate``, ``~frame_id``, ``~grasp_action``,
``~grasp_timeout``, ``~grasp_view_timeout``, ``~auto_wrist``, ``~use_gaze``, ``~gaze_units``,
``~gaze_gain``, ``~gaze_max_speed``, ``~gaze_center_radius``, ``~gaze_approach_speed``,
``~gaze_dwell_radius``, ``~gaze_dwell_time``, ``~gaze_timeout``
(:mod:`fastorient.ros.teleop_params`).
"""
import collections
import dataclasses
import threading

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PointStamped, TwistStamped
from sensor_msgs.msg import CameraInfo, Joy
from std_msgs.msg import Bool, String

from fastorient.msg import GraspAction, GraspGoal, Orientation
from fastorient.ros.teleop_params import (GAZE_PARAMS, PARAMS, _config_from,  # noqa: F401 (re-exported)
                                          gaze_config, joystick_config, node_params)
from fastorient.teleop.arbiter import GraspView, TeleopArbiter
from fastorient.teleop.gaze import GazeController
from fastorient.teleop.joystick import JoystickConfig, JoystickMapper  # noqa: F401 (re-exported)


def joystick_config_from_params():
    """JoystickConfig from the private parameters (defaults: JoystickConfig's; teleop_twist_joy's names)."""
    return joystick_config(rospy.get_param)


def gaze_config_from_params():
    """GazeConfig from the ``~gaze_*`` private parameters."""
    return gaze_config(rospy.get_param)


class TeleopNode:
    """Reads the parameters, wires the topics and the grasp action client.

    Raises:
        ValueError: an invalid parameter (the message names it).
    """

    def __init__(self):
        self.joy_config = joystick_config_from_params()
        cfg = node_params(rospy.get_param)
        self.publish_rate, self.check_rate = cfg["publish_rate"], cfg["check_rate"]
        self.frame_id = cfg["frame_id"]
        self.grasp_action, self.grasp_timeout = cfg["grasp_action"], cfg["grasp_timeout"]
        self.use_gaze, self.gaze_units = cfg["use_gaze"], cfg["gaze_units"]
        self.gaze_config = gaze_config_from_params() if self.use_gaze else None

        self._lock = threading.RLock()
        self.mapper = JoystickMapper(self.joy_config)
        self.gaze = GazeController(self.gaze_config) if self.use_gaze else None
        self.view = GraspView(cfg["grasp_view_timeout"])
        self.image_size = None
        self.arbiter = TeleopArbiter(auto_wrist=cfg["auto_wrist"])
        self._state = None
        self._last_twist_t = None
        # actionlib calls done/feedback callbacks holding its own locks, and send_goal/cancel
        # take them: the callbacks only queue events (deque.append is thread-safe), which the
        # input and timer callbacks handle under self._lock -- no lock-order deadlock.
        self._events = collections.deque()

        c = self.joy_config
        rospy.loginfo(
            "teleop_node: axis_linear=%s scale_linear=%s scale_linear_turbo=%s enable_button=%d "
            "enable_turbo_button=%d require_enable_button=%s grasp_button=%d cancel_button=%d "
            "auto_wrist_button=%d wrist_ccw_button=%d wrist_cw_button=%d scale_wrist=%.2f rad/s "
            "layout=%s axes x %s buttons deadzone=%.3f timeout=%.2f s max_speed=%.3f m/s",
            c.axis_linear, c.scale_linear, c.scale_linear_turbo, c.enable_button,
            c.enable_turbo_button, c.require_enable_button, c.grasp_button, c.cancel_button,
            c.auto_wrist_button, c.wrist_ccw_button, c.wrist_cw_button, c.scale_wrist,
            c.axes_count or "any", c.buttons_count or "any", c.deadzone, c.timeout, c.max_speed)
        rospy.loginfo(
            "teleop_node: publish_rate=%.1f Hz check_rate=%.1f Hz (a silent pad stops within "
            "%.2f s) frame_id=%r grasp_action=%s grasp_timeout=%.1f s grasp_view_timeout=%.2f s "
            "auto_wrist=%s use_gaze=%s", self.publish_rate, self.check_rate,
            c.timeout + 1.0 / self.check_rate, self.frame_id, rospy.resolve_name(self.grasp_action),
            self.grasp_timeout, self.view.timeout, self.arbiter.auto_wrist, self.use_gaze)
        if self.use_gaze:
            rospy.loginfo("teleop_node: gaze units=%s %s", self.gaze_units,
                          dataclasses.asdict(self.gaze_config))

        self.twist_pub = rospy.Publisher("camera_twist", TwistStamped, queue_size=10)
        self.state_pub = rospy.Publisher("~state", String, queue_size=1, latch=True)
        self.auto_wrist_pub = rospy.Publisher("auto_wrist/enable", Bool, queue_size=1, latch=True)
        self.client = actionlib.SimpleActionClient(self.grasp_action, GraspAction)
        self._set_state("idle")
        self._publish_auto_wrist()
        rospy.Subscriber("joy", Joy, self.on_joy, queue_size=10)
        rospy.Subscriber("orientation", Orientation, self.on_orientation, queue_size=1)
        if self.use_gaze:
            rospy.Subscriber("gaze", PointStamped, self.on_gaze, queue_size=10)
            rospy.Subscriber("camera_info", CameraInfo, self.on_camera_info, queue_size=1)
        self.timer = rospy.Timer(rospy.Duration(1.0 / self.check_rate), self.on_timer)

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

    def _step(self, manual, gaze_cmd, t, repeat=False):
        self._act(self.arbiter.step(manual, gaze_cmd, self.view.problem(t)), t, repeat)

    def on_joy(self, msg):
        if self._too_old(msg.header, self.joy_config.timeout, "Joy"):
            return
        with self._lock:
            self._drain_events()
            t = rospy.get_time()
            cmd = self.mapper.update(msg.axes, msg.buttons, t)
            if cmd.problem:
                rospy.logwarn_throttle(2.0, "teleop_node: Joy rejected (%s): no motion", cmd.problem)
            self._step(cmd, self.gaze.command(t) if self.gaze else None, t)

    def on_orientation(self, msg):
        with self._lock:
            self.view.observe(msg.found, msg.gripper_angle, rospy.get_time())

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
            self._step(self.mapper.command(t), cmd, t)

    def on_timer(self, _event):
        with self._lock:
            self._drain_events()
            if self.arbiter.grasp_active and self.client.get_state() == GoalStatus.LOST:
                rospy.logerr("teleop_node: the grasp goal was lost (action server gone?)")
                self._grasp_done(GoalStatus.LOST, None)
            t = rospy.get_time()
            self._step(self.mapper.command(t), self.gaze.command(t) if self.gaze else None, t, repeat=True)

    # ---------------------------------------------------------------------------- outputs
    def _set_state(self, state):
        if state != self._state:
            self._state = state
            self.state_pub.publish(String(data=state))

    def _publish_auto_wrist(self):
        on = self.arbiter.auto_wrist
        self.auto_wrist_pub.publish(Bool(data=on))
        rospy.loginfo("teleop_node: automatic wrist control %s%s", "ON" if on else "OFF",
                      "" if on else " (the wrist buttons turn the wrist)")

    def _publish_twist(self, linear, wrist_rate, t):
        msg = TwistStamped()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.frame_id
        msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z = linear
        msg.twist.angular.z = wrist_rate   # only with automatic wrist control off (the arbiter)
        self.twist_pub.publish(msg)
        self._last_twist_t = t

    def _act(self, decision, t, repeat=False):
        if decision.auto_wrist_changed:
            self._publish_auto_wrist()
        if decision.wrist_ignored:
            rospy.logwarn_throttle(2.0, "teleop_node: automatic wrist control is on: the wrist "
                                   "buttons do nothing (press the auto-wrist button to turn it off)")
        if decision.refused:
            rospy.logwarn("teleop_node: grasp refused: %s; drive the camera onto an object first "
                          "(no goal sent, nothing moved)", decision.refused)
            self._set_state("refused:" + decision.refused.split(":", 1)[0])
            return
        if decision.twist is not None:
            # The timer (check_rate) repeats an ongoing motion only at publish_rate.
            due = (not repeat or decision.source not in ("joystick", "gaze") or self._last_twist_t is None
                   or t - self._last_twist_t >= 1.0 / self.publish_rate - 0.5 / self.check_rate)
            if due:
                self._publish_twist(decision.twist, decision.wrist_rate, t)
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
