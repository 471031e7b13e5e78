"""grasp_supervisor: the `grasp` action (fastorient/Grasp) through the robot interface only.

The decisions are :class:`fastorient.control.supervisor.GraspSupervisor`'s and the motions are
:class:`fastorient.control.motion_executor.MotionExecutor`'s -- the same objects the lock-step
evaluation steps (:mod:`fastorient.eval.lockstep`). This node builds an
:class:`~fastorient.control.supervisor.Observation` from ROS messages on every tick (``~rate``)
and every new wrist frame, and sends what the executor says:

    camera_twist     geometry_msgs/TwistStamped (``~camera_frame``) -> arm_bridge_node: the ViSP
                     servo's twists and the Cartesian moves (back off, top-down pre-grasp, final
                     approach, lift), closed-loop on tf
    wrist_command    std_msgs/Float64 (rad, wrist_3 target) -> arm_bridge_node
    ~gripper_action  control_msgs/GripperCommandAction (default gripper_controller/gripper_cmd)

It reads ``wrist_camera/image_raw`` (or ``wrist_camera/image_raw/compressed`` with
``~image_transport: compressed``; an undecodable frame is rejected like a malformed one: no
frame, so nothing moves on it) + ``camera_info``, ``joint_states`` (the wrist angle, the
joint-limit check, the finger gap when the gripper's joints are in it) and tf (``~world_frame``
-> ``~camera_frame``, from robot_state_publisher). The table top is the parameter
``~surface_z`` (in ``~world_frame``). Nothing here calls a simulator service: the grasp starts
from wherever the camera is, on the object in view; the object is held when the gripper stalled
on it before closing fully. A goal is preempted (cancelled, or replaced by a new goal) at any
stage: zero twist, wrist target cancelled, result with success=false. Aborts carry the
supervisor's reason.

Every goal ends with a result and a zero twist, whatever happens (issue 13): a cancel or a new
goal closes a :class:`~fastorient.control.supervisor.gate.MotionGate` (zero twist at once, no
later motion); a shutdown (a ``required`` node died, Ctrl-C) ends the goal from a rospy shutdown
hook, *before* rospy closes the topics -- ``rospy.is_shutdown()`` turns true only once they are
closed, and rospy drops what is published then; bad goal fields and unexpected errors abort.

Parameters: every SupervisorConfig field (:mod:`fastorient.ros.supervisor_params`), every
fastorient.Params field (as for fastorient_node), every MotionConfig field as ``~motion_<name>``,
and :data:`NODE_PARAMS`.

This module holds the parameters, the action server and the goal loop (stopping, actuation,
the result); the subscribers' callbacks, the camera pose from tf and the wait for the inputs are
in :mod:`fastorient.ros.grasp_inputs` (a mixin).
"""
import dataclasses
import threading
import time

import actionlib
import numpy as np
import rospy
import tf2_ros
from control_msgs.msg import GripperCommandAction, GripperCommandGoal
from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import CameraInfo, JointState
from std_msgs.msg import Float64
from std_srvs.srv import SetBool

from fastorient import FastOrient
from fastorient.control.motion_executor import MotionExecutor
from fastorient.control.supervisor import GraspSupervisor, Observation, Stage
from fastorient.control.supervisor.gate import MotionGate, goal_timeout
from fastorient.msg import GraspAction, GraspFeedback, GraspResult
from fastorient.ros import image_topic, supervisor_params
from fastorient.ros.compressed_image import TRANSPORTS, decoder_for
from fastorient.ros.grasp_inputs import GraspInputs
from fastorient.ros.node_params import Param, finite, one_of, positive, read_params
from fastorient.ros.param_conversion import field_names, params_from

UR_JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint",
             "wrist_3_joint"]
NODE_PARAMS = {
    "rate": Param(50.0, float, positive, "[Hz] supervisor ticks (the arm bridge's watchdog is 0.1 s)"),
    "timeout": Param(60.0, float, positive, "[s] whole-goal limit when the goal says 0"),
    "info_timeout": Param(5.0, float, positive, "[s] wait for camera_info, joint_states, tf, the gripper"),
    "tf_timeout": Param(0.25, float, positive, "[s] an older camera pose is no pose: nothing moves on it"),
    "settle_timeout": Param(1.0, float, positive, "[s] at the end, wait this long at most for the arm to stop"),
    "camera_frame": Param("wrist_camera_optical_frame", str, doc="the wrist camera's optical frame"),
    "world_frame": Param("world", str, doc="the frame of ~surface_z (tf parent of the arm)"),
    "surface_z": Param(None, float, finite, "[m] the table top's height in ~world_frame (required)"),
    "gripper_action": Param("gripper_controller/gripper_cmd", str, doc="control_msgs/GripperCommand action"),
    "servo_enable_service": Param("servo_node/enable", str, doc="switched off while a goal runs; '' = none"),
    "arm_joints": Param(UR_JOINTS, list, doc="the six arm joints in joint_states"),
    "finger_joints": Param(["left_finger_joint", "right_finger_joint"], list,
                           doc="prismatic finger joints (their sum is the gap); [] = none reported"),
    "buff_size": Param(2 ** 24, int, positive, "[bytes] image subscriber buffer"),
    "image_transport": Param("raw", str, one_of(*TRANSPORTS), "raw or compressed (<image>/compressed)"),
}

class GraspSupervisorNode(GraspInputs):
    """The action server; one goal at a time, run in actionlib's goal thread.

    Raises:
        ValueError: a bad or missing parameter (the message names it).
    """

    def __init__(self):
        node = read_params(NODE_PARAMS, rospy.get_param, "grasp_supervisor", rospy.loginfo)
        if node["surface_z"] is None:
            raise ValueError("~surface_z (the table top's height in ~world_frame, m) must be set")
        self.node_cfg = node
        sup_values = {k: rospy.get_param("~" + k) for k in supervisor_params.defaults()
                      if rospy.has_param("~" + k)}
        self.config = supervisor_params.config_from(sup_values)
        self.motion_config = supervisor_params.motion_config_from(rospy.get_param)
        lib_values = {k: rospy.get_param("~" + k) for k in field_names() if rospy.has_param("~" + k)}
        self.params = params_from(lib_values)
        self.detector = FastOrient(self.params)
        self.detector.warm_up()
        rospy.loginfo("grasp_supervisor: SupervisorConfig(%s)", supervisor_params.describe(self.config))
        rospy.loginfo("grasp_supervisor: %r", self.motion_config)
        rospy.loginfo("grasp_supervisor: FastOrient %r", self.params)

        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._frame = None            # (rgb, seq, stamp [s])
        self._frame_seq = 0
        self._intrinsics = None
        self._joints = None           # (arm q (6,), finger gap or None)
        self._gripper = None          # GripperState of the last finished goal
        self._twisting = False
        self._speed = None            # fastest arm joint (rad/s) in the last joint_states, if given
        self._joints_at = 0.0         # time.monotonic() of the last joint_states
        self._stop_reason = None      # set by the shutdown hook: the goal must end now
        self._preempt_reason = None   # why actionlib preempted the goal
        self._goal_idle = threading.Event()
        self._goal_idle.set()

        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.twist_pub = rospy.Publisher("camera_twist", TwistStamped, queue_size=1)
        self.wrist_pub = rospy.Publisher("wrist_command", Float64, queue_size=1)
        self.gripper = actionlib.SimpleActionClient(node["gripper_action"], GripperCommandAction)
        self._gate = MotionGate(self._stop_now)
        self._to_rgb = decoder_for(node["image_transport"])
        image_topic.subscribe("wrist_camera/image_raw", node["image_transport"], self._on_image, queue_size=1,
                              buff_size=int(node["buff_size"]), tcp_nodelay=True)
        rospy.Subscriber("wrist_camera/camera_info", CameraInfo, self._on_info, queue_size=1)
        rospy.Subscriber("joint_states", JointState, self._on_joints, queue_size=1)
        self.server = actionlib.SimpleActionServer("grasp", GraspAction, execute_cb=self._execute,
                                                   auto_start=False)
        self.server.register_preempt_callback(self._on_preempt)
        rospy.on_shutdown(self._on_shutdown)
        self.server.start()

    # ------------------------------------------------------------- stopping
    def _stop_now(self):
        """Zero twist and cancel the wrist target (the MotionGate calls it under its lock)."""
        self._publish_twist(np.zeros(6))
        self.wrist_pub.publish(Float64(float("nan")))

    def _on_preempt(self):
        """actionlib: the client cancelled the goal, or a new goal replaces it."""
        self._preempt_reason = "preempted: " + ("a new goal replaced this one" if self.server.is_new_goal_available()
                                                else "cancelled by the client")
        self._gate.close(self._preempt_reason)
        self._wake.set()

    def _on_shutdown(self):
        """rospy shutdown hook (before the topics close): end a running goal, let its result leave."""
        self._stop_reason = "shutting down: the node was stopped (a required node died, or the launch ended)"
        self._gate.close(self._stop_reason)
        self._wake.set()
        if not self._goal_idle.is_set():
            if not self._goal_idle.wait(2.0):
                rospy.logerr("grasp_supervisor: the goal did not end within 2 s of the shutdown")
            time.sleep(0.2)  # the result and the stop are sent by rospy's publisher threads

    def _abort_early(self, message):
        """End the goal before the supervisor started: stop, then an aborted result."""
        self._gate.close(message)
        rospy.logwarn("grasp_supervisor: goal aborted: %s", message)
        self.server.set_aborted(GraspResult(success=False, stage="IDLE", message=message), message)

    # ------------------------------------------------------------- the goal
    def _execute(self, goal):
        """actionlib's goal thread: one goal from start to result (always a result)."""
        self._goal_idle.clear()
        self._preempt_reason = None
        self._gate.open()
        try:
            self._run_goal(goal)
        except Exception as err:  # whatever went wrong: stop, and say so in the result
            rospy.logerr("grasp_supervisor: the goal failed: %s", err, exc_info=True)
            if self.server.is_active():
                self._abort_early(f"internal error: {type(err).__name__}: {err}")
        finally:
            self._gate.close("no goal")
            self._goal_idle.set()

    def _run_goal(self, goal):
        try:
            timeout = goal_timeout(goal.timeout, self.node_cfg["timeout"])
        except ValueError as err:
            self._abort_early(str(err))
            return
        t_goal = time.monotonic()
        self._switch_servo_node_off()
        missing = self._wait_inputs()
        if self._stop_reason is not None:
            self._abort_early(self._stop_reason)
            return
        if missing and not self.server.is_preempt_requested():
            self._abort_early(f"no {missing}: is the robot interface (driver, robot_state_publisher, camera) up?")
            return
        sup = GraspSupervisor(dataclasses.replace(self.config, total_timeout=timeout), self.detector)
        executor = MotionExecutor(self.motion_config)
        with self._lock:
            last_seq_seen = self._frame[1] if self._frame is not None else 0
        reason_override = None
        stage = None
        last_feedback = 0.0
        sup.start(rospy.get_time())
        while not sup.done:
            if self._stop_reason is not None or rospy.is_shutdown():
                sup.cancel(self._stop_reason or "shutting down")
            elif self.server.is_preempt_requested():
                sup.cancel(self._preempt_reason or "preempted")
            elif time.monotonic() - t_goal > timeout:  # backstop for a clock that stopped
                reason_override = f"timeout: the grasp took more than {timeout:g} s"
                sup.cancel(reason_override)
            with self._lock:
                frame, gripper = self._frame, self._gripper
            rgb = seq = stamp = None
            if frame is not None and frame[1] > last_seq_seen:
                rgb, seq, stamp = frame
                last_seq_seen = seq
            joints = self._joints
            cam_pos, cam_rot = self._camera_pose()
            t = rospy.get_time()
            obs = Observation(
                t=t, rgb=rgb, frame_seq=seq, frame_stamp=stamp, intrinsics=self._intrinsics,
                wrist_angle=joints[0][5] if joints else None, joint_positions=joints[0] if joints else None,
                camera_position=cam_pos, camera_rotation=cam_rot, surface_z=self.node_cfg["surface_z"],
                done_seq=executor.done_seq, failed_seq=executor.failed_seq, gripper=executor.gripper,
                gripper_opening=joints[1] if joints else None)
            cmd = sup.update(obs)
            # The executor reads the clock and the pose after the decision: a move's stall clock
            # starts when its first twist goes out, not before a decision that took long.
            cam_pos, cam_rot = self._camera_pose()
            act = executor.step(cmd, rospy.get_time(), cam_pos, cam_rot, obs.wrist_angle, gripper)
            self._send(act)
            now = time.monotonic()
            if sup.stage != stage or now - last_feedback > 0.5:
                if sup.stage != stage:
                    rospy.loginfo("grasp_supervisor: %s (%s)", sup.stage.value, cmd.message)
                stage = sup.stage
                last_feedback = now
                if not sup.done:
                    self.server.publish_feedback(GraspFeedback(stage=stage.value, elapsed=now - t_goal))
            if executor.message and executor.failed_seq == cmd.seq:
                rospy.logwarn("grasp_supervisor: %s", executor.message)
            if not sup.done:
                self._wake.wait(1.0 / self.node_cfg["rate"])
                self._wake.clear()
        if self._stop_reason is None:
            self._settle()
        self._gate.close("goal ended")
        self._finish(sup, reason_override)

    def _settle(self, still=0.02):
        """After the STOP: wait (up to ~settle_timeout) until no arm joint moves faster than ``still``
        rad/s, so that a result means the arm has stopped. Without velocities in joint_states, or without
        joint_states newer than ~tf_timeout (the driver is gone), no wait."""
        deadline = time.monotonic() + self.node_cfg["settle_timeout"]
        while time.monotonic() < deadline and not rospy.is_shutdown() and self._stop_reason is None:
            speed = self._speed
            if speed is None or speed < still or time.monotonic() - self._joints_at > self.node_cfg["tf_timeout"]:
                return
            time.sleep(0.02)
        rospy.logwarn("grasp_supervisor: the arm still moves %.3f rad/s %g s after the stop", self._speed,
                      self.node_cfg["settle_timeout"])

    def _send(self, act):
        """Carry out one Actuation through the MotionGate: motion only while it is open."""
        moving = not act.stop and (bool(np.any(act.twist != 0)) or act.wrist_target is not None
                                   or act.gripper_goal is not None)
        self._gate.send(moving, lambda: self._actuate(act))

    def _actuate(self, act):
        """Carry out one Actuation: twist, wrist target, gripper goal, or stop."""
        if act.stop:
            self._publish_twist(np.zeros(6))
            self.wrist_pub.publish(Float64(float("nan")))   # cancel a running wrist target
            if self.gripper.simple_state != actionlib.SimpleGoalState.DONE:
                self.gripper.cancel_goal()
            return
        if act.wrist_target is not None:
            self.wrist_pub.publish(Float64(float(act.wrist_target)))
        if act.gripper_goal is not None:
            gap, effort, seq = act.gripper_goal
            goal = GripperCommandGoal()
            goal.command.position, goal.command.max_effort = float(gap), float(effort)
            self.gripper.send_goal(goal, done_cb=lambda state, result, s=seq: self._on_gripper_done(s, state, result))
        moving = bool(np.any(act.twist != 0))
        if moving or self._twisting:  # a zero twist once after motion stops the arm now
            self._publish_twist(act.twist)

    def _publish_twist(self, twist):
        twist = np.asarray(twist, dtype=float)
        if not np.all(np.isfinite(twist)):  # never send motion from bad numbers
            twist = np.zeros(6)
        msg = TwistStamped()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.node_cfg["camera_frame"]
        (msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z,
         msg.twist.angular.x, msg.twist.angular.y, msg.twist.angular.z) = map(float, twist)
        self.twist_pub.publish(msg)
        self._twisting = bool(np.any(twist))

    def _switch_servo_node_off(self):
        name = self.node_cfg["servo_enable_service"]
        if not name:
            return
        try:
            rospy.wait_for_service(name, timeout=0.2)
            rospy.ServiceProxy(name, SetBool)(False)
        except (rospy.ServiceException, rospy.ROSException):
            pass  # no servo_node running: nothing else drives camera_twist

    def _finish(self, sup, reason_override):
        res = sup.result
        out = supervisor_params.result_message(res, reason_override, GraspResult())
        rospy.loginfo("grasp_supervisor: %s: %s (stages %s)", res.status.value, out.message,
                      ", ".join(f"{k} {v:.2f} s" for k, v in res.stage_times.items()))
        if res.status == Stage.SUCCEEDED:
            self.server.set_succeeded(out, out.message)
        elif res.status == Stage.CANCELLED and reason_override is None and self.server.is_preempt_requested():
            self.server.set_preempted(out, out.message)
        else:
            self.server.set_aborted(out, out.message)


def main():
    """Entry point of scripts/grasp_supervisor."""
    rospy.init_node("grasp_supervisor")
    try:
        GraspSupervisorNode()
    except ValueError as err:
        rospy.logfatal("grasp_supervisor: %s", err)
        raise SystemExit(1)
    rospy.spin()
