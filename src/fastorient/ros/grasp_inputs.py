"""grasp_supervisor's inputs: a mixin of :class:`~fastorient.ros.grasp_supervisor_node.GraspSupervisorNode`.

The ROS messages the node reads, converted to what an
:class:`~fastorient.control.supervisor.Observation` is built from, and kept as the newest of
each: the wrist frame (``_on_image``: rgb, sequence number, stamp; an undecodable frame is
rejected: no frame), the intrinsics (``_on_info``; a camera_info without a calibration is
ignored), the arm's joints and finger gap and the fastest joint's speed (``_on_joints``), the
last finished gripper goal (``_on_gripper_done``) and the camera's pose from tf
(``_camera_pose``; none when older than ``~tf_timeout``). ``_wait_inputs`` waits, at the start of
a goal, until they are all there (and the gripper action server).

The state and the subscriptions are the node's (``__init__``); these methods need its
``node_cfg``, ``_lock``, ``_wake``, ``_to_rgb``, ``tf_buffer``, ``gripper``, ``server`` and
``_stop_reason``, and set ``_frame``, ``_frame_seq``, ``_intrinsics``, ``_joints``,
``_joints_at``, ``_speed`` and ``_gripper``.
"""
import time

import numpy as np
import rospy
import tf2_ros

from fastorient.control.supervisor import GripperState
from fastorient.ros.camera_info_conversion import intrinsics_from_camera_info
from fastorient.ros.image_conversion import ImageRejected
from fastorient.ros.pose_conversion import quaternion_to_rot


class GraspInputs:
    """The subscribers' callbacks, the camera pose from tf and the wait for all of them."""

    def _on_image(self, msg):
        try:
            rgb = self._to_rgb(msg)
        except ImageRejected as err:
            rospy.logerr_throttle(2.0, f"grasp_supervisor: image rejected: {err}")
            return
        with self._lock:
            self._frame_seq += 1
            self._frame = (rgb, self._frame_seq, msg.header.stamp.to_sec())
        self._wake.set()

    def _on_info(self, msg):
        intr = intrinsics_from_camera_info(msg, "grasp_supervisor")
        if intr is not None:
            self._intrinsics = intr

    def _on_joints(self, msg):
        pos = dict(zip(msg.name, msg.position))
        arm = self.node_cfg["arm_joints"]
        if not all(n in pos for n in arm):
            return
        fingers = [pos[n] for n in self.node_cfg["finger_joints"] if n in pos]
        gap = float(np.sum(fingers)) if fingers and len(fingers) == len(self.node_cfg["finger_joints"]) else None
        self._joints = (tuple(float(pos[n]) for n in arm), gap)
        self._joints_at = time.monotonic()
        if len(msg.velocity) == len(msg.name):
            vel = dict(zip(msg.name, msg.velocity))
            self._speed = max(abs(float(vel[n])) for n in arm)

    def _on_gripper_done(self, seq, state, result):
        if result is None:
            rospy.logwarn("grasp_supervisor: gripper goal ended (state %d) without a result", state)
            return
        with self._lock:
            self._gripper = GripperState(position=float(result.position), effort=float(result.effort),
                                         stalled=bool(result.stalled), reached_goal=bool(result.reached_goal),
                                         seq=seq)
        self._wake.set()

    def _camera_pose(self):
        """The camera's newest world pose from tf, (position (3,), rotation 3x3), or (None, None) when
        there is none or it is older than ``~tf_timeout``."""
        try:
            ts = self.tf_buffer.lookup_transform(self.node_cfg["world_frame"], self.node_cfg["camera_frame"],
                                                 rospy.Time(0))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException):
            return None, None
        age = (rospy.Time.now() - ts.header.stamp).to_sec()
        if age > self.node_cfg["tf_timeout"]:  # a late driver or robot_state_publisher: hold still
            rospy.logwarn_throttle(2.0, f"grasp_supervisor: camera pose from tf is {age:.2f} s old: holding still")
            return None, None
        t = ts.transform
        q = (t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w)
        return (np.array([t.translation.x, t.translation.y, t.translation.z]), quaternion_to_rot(q))

    def _wait_inputs(self):
        """'' when camera_info, joint_states, tf and the gripper action are there, else what is missing."""
        deadline = time.monotonic() + self.node_cfg["info_timeout"]
        while not rospy.is_shutdown() and self._stop_reason is None and not self.server.is_preempt_requested():
            missing = [name for name, ok in (
                ("camera_info", self._intrinsics is not None), ("joint_states", self._joints is not None),
                (f"tf {self.node_cfg['world_frame']} -> {self.node_cfg['camera_frame']}",
                 self._camera_pose()[0] is not None),
                (f"gripper action {self.node_cfg['gripper_action']}", self.gripper.wait_for_server(
                    rospy.Duration(0.01)))) if not ok]
            if not missing or time.monotonic() > deadline:
                return ", ".join(missing)
            time.sleep(0.05)
        return ""


__all__ = ["GraspInputs"]
