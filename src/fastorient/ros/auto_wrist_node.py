"""auto_wrist_node: the wrist follows the object in view while the user drives.

FastOrient (fastorient_node) runs on every wrist-camera frame; this node turns each result into a
wrist_3 target with :class:`fastorient.teleop.auto_wrist.AutoWrist` (the rules are there,
unit-tested without ROS) and sends set-points to the arm bridge, so the same works on a real arm.
Any user input that moves the camera (joystick, keyboard, gaze) gets automatic wrist control
this way; the grasp supervisor takes the wrist over while a grasp goal runs.

Topics:
    orientation         fastorient/Orientation in: FastOrient's result (header = the image's);
    joint_states        sensor_msgs/JointState in: ``~wrist_joint`` is read at each frame's stamp;
    camera_info         sensor_msgs/CameraInfo in: image size (and intrinsics for the distance);
    ~enable             std_msgs/Bool in: the user's toggle (teleop_node publishes it, latched);
    grasp_status        actionlib_msgs/GoalStatusArray in (the grasp action's ``status``): paused
                        while a goal is pending or active, or while status stops for
                        ``~grasp_status_timeout`` s after a goal was seen (the server is gone);
    wrist_command       std_msgs/Float64 out at ``~rate`` while turning: wrist_3 set-point (rad);
                        one NaN (cancel) when it must hold still; nothing while paused;
    ~state              fastorient/AutoWristState out at ``~rate``.

With ``~surface_z`` set (the table top's z in ``~world_frame``), the camera's distance to the
table along the ray through the target's centroid (tf at the frame's stamp) drives the
``freeze_distance`` rule; without it only the fills-the-view rule freezes.

Parameters: :data:`PARAMS` (every AutoWristConfig field but the limits, plus the node's own),
logged at start-up; config/auto_wrist.yaml lists them. wrist_3's limits come from the URDF
(``robot_description``) less the arm bridge's ``joint_margin``.
"""
from __future__ import annotations

import math
import threading

import rospy
import tf2_ros
from actionlib_msgs.msg import GoalStatus, GoalStatusArray
from sensor_msgs.msg import CameraInfo, JointState
from std_msgs.msg import Bool, Float64

from fastorient.control import grasp_geometry
from fastorient.control.arm_bridge import BridgeConfig
from fastorient.control.arm_kinematics import ArmChain
from fastorient.control.wrist import WristLimits
from fastorient.msg import AutoWristState, Orientation
from fastorient.ros.arm_bridge_node import package_urdf
from fastorient.ros.camera_info_conversion import intrinsics_from_camera_info
from fastorient.ros.node_params import Param, at_least_one, non_negative, positive, read_params
from fastorient.ros.pose_conversion import quaternion_to_rot
from fastorient.teleop.auto_wrist import AutoWrist, AutoWristConfig, JointHistory, Observation

NODE = "auto_wrist_node"
_ACTIVE = (GoalStatus.PENDING, GoalStatus.ACTIVE, GoalStatus.PREEMPTING, GoalStatus.RECALLING)


def _sign(value) -> None:
    if value not in (1, -1):
        raise ValueError("must be +1 or -1")


_C = AutoWristConfig()
_CHECKS = {"window": at_least_one, "switch_frames": at_least_one, "lost_frames": at_least_one,
           "freeze_distance": non_negative, "freeze_margin": non_negative, "image_sign": _sign}
_DOCS = {
    "window": "frames in the axial median", "deadband": "[rad] start turning beyond this error",
    "settle_band": "[rad] stop turning within this", "max_rate": "[rad/s] set-point speed",
    "max_lead": "[rad] set-point at most this ahead of the wrist",
    "max_frame_age": "[s] older newest result: hold",
    "switch_distance": "centroid jump (fraction of image width) = another target",
    "switch_frames": "frames a new target must persist", "lost_frames": "misses that forget the track",
    "freeze_distance": "[m] closer to the object: freeze; 0 = off",
    "freeze_fill": "mask area fraction that freezes", "freeze_span": "bbox fraction of width/height that freezes",
    "freeze_margin": "unfreeze this fraction beyond the limits", "image_sign": "+1: wrist_3 + turns the image CCW",
}
#: Private parameters: the node's own, then AutoWristConfig's fields (same names and defaults).
PARAMS = {
    "enabled": Param(True, bool, doc="initial state of the toggle"),
    "rate": Param(20.0, float, positive, "[Hz] set-points and state"),
    "wrist_joint": Param("wrist_3_joint", str, doc="the joint that turns the camera"),
    "robot_description": Param("robot_description", str, doc="parameter holding the URDF"),
    "base_frame": Param("base_link", str, doc="root of the URDF chain"),
    "camera_frame": Param("wrist_camera_optical_frame", str, doc="tip of the chain"),
    "world_frame": Param("world", str, doc="frame of ~surface_z"),
    "surface_z": Param(math.nan, float, doc="[m] table top z in world_frame; NaN = no distance rule"),
    "grasp_status_timeout": Param(2.0, float, positive, "[s] no grasp status after a goal: unpause"),
    "joint_tolerance": Param(0.1, float, positive, "[s] joint sample at most this far from a frame"),
    **{f: Param(getattr(_C, f), type(getattr(_C, f)), _CHECKS.get(f, positive), _DOCS[f])
       for f in _DOCS},
}


def wrist_limits(urdf_source, base, tip, joint) -> WristLimits:
    """wrist_3's limits from the URDF less the bridge's margin (the bridge refuses beyond it)."""
    chain = ArmChain.from_urdf(urdf_source, base=base, tip=tip)
    if chain.joint_names[-1] != joint:
        raise ValueError(f"~wrist_joint {joint!r} is not the last joint of the chain "
                         f"{base} -> {tip} ({chain.joint_names[-1]!r})")
    margin = BridgeConfig().joint_margin
    return WristLimits(chain.lower[-1] + margin, chain.upper[-1] - margin, chain.max_velocity[-1])


class AutoWristNode:
    """Subscriptions, the control timer and the state; the rules live in AutoWrist.

    Raises:
        ValueError: a bad parameter or URDF (the message says which).
    """

    def __init__(self):
        cfg = read_params(PARAMS, rospy.get_param, NODE, rospy.loginfo)
        self.cfg = cfg
        source = rospy.get_param(cfg["robot_description"], None) or str(package_urdf())
        limits = wrist_limits(source, cfg["base_frame"], cfg["camera_frame"], cfg["wrist_joint"])
        config = AutoWristConfig(**{f: cfg[f] for f in _DOCS}, limits=limits)
        self.dt = 1.0 / cfg["rate"]
        self.auto = AutoWrist(config, enabled=cfg["enabled"])
        self.joints = JointHistory()
        self.intrinsics, self.image_size = None, None
        self._lock = threading.Lock()
        self._grasp_seen_t = None     # last status that listed an active goal
        self._last_status_t = None
        self.tf_buffer = tf2_ros.Buffer(rospy.Duration(5.0))
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        rospy.loginfo("%s: wrist_3 limits %.3f..%.3f rad", NODE, limits.lower, limits.upper)
        self.wrist_pub = rospy.Publisher("wrist_command", Float64, queue_size=1)
        self.state_pub = rospy.Publisher("~state", AutoWristState, queue_size=1)
        rospy.Subscriber("joint_states", JointState, self._on_joints, queue_size=5)
        rospy.Subscriber("camera_info", CameraInfo, self._on_info, queue_size=1)
        rospy.Subscriber("~enable", Bool, self._on_enable, queue_size=1)
        rospy.Subscriber("grasp_status", GoalStatusArray, self._on_grasp_status, queue_size=1)
        rospy.Subscriber("orientation", Orientation, self._on_orientation, queue_size=1)
        self.timer = rospy.Timer(rospy.Duration(self.dt), self._on_timer)

    # ---------------------------------------------------------------------- inputs
    def _on_joints(self, msg):
        try:
            q = msg.position[list(msg.name).index(self.cfg["wrist_joint"])]
        except (ValueError, IndexError):
            return
        t = msg.header.stamp.to_sec() if not msg.header.stamp.is_zero() else rospy.get_time()
        with self._lock:
            self.joints.add(t, float(q))

    def _on_info(self, msg):
        intr = intrinsics_from_camera_info(msg, NODE)
        if intr is None:
            return
        with self._lock:
            self.intrinsics, self.image_size = intr, (msg.width, msg.height)

    def _on_enable(self, msg):
        with self._lock:
            if bool(msg.data) != self.auto.enabled:
                rospy.loginfo(f"{NODE}: automatic wrist control {'on' if msg.data else 'off'}")
            self.auto.set_enabled(bool(msg.data))

    def _on_grasp_status(self, msg):
        now = rospy.get_time()
        active = any(s.status in _ACTIVE for s in msg.status_list)
        with self._lock:
            self._last_status_t = now
            self._grasp_seen_t = now if active else None
            if active != self.auto.paused:
                rospy.loginfo(f"{NODE}: {'a grasp runs: paused' if active else 'grasp over: following again'}")
            self.auto.set_paused(active)

    def _distance(self, msg):
        if not math.isfinite(self.cfg["surface_z"]) or self.intrinsics is None:
            return None
        try:
            tf = self.tf_buffer.lookup_transform(self.cfg["world_frame"],
                                                 msg.header.frame_id or self.cfg["camera_frame"],
                                                 msg.header.stamp, rospy.Duration(0.05))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException,
                tf2_ros.ExtrapolationException) as err:
            rospy.logwarn_throttle(5.0, f"{NODE}: no camera pose for the distance rule: {err}")
            return None
        p, r = tf.transform.translation, tf.transform.rotation
        origin = (p.x, p.y, p.z)
        ray = grasp_geometry.pixel_ray(msg.centroid.x, msg.centroid.y, self.intrinsics,
                                       quaternion_to_rot((r.x, r.y, r.z, r.w)))
        hit = grasp_geometry.intersect_plane_z(origin, ray, self.cfg["surface_z"])
        return None if hit is None else math.dist(origin, hit)

    def _on_orientation(self, msg):
        t = msg.header.stamp.to_sec() if not msg.header.stamp.is_zero() else rospy.get_time()
        distance = self._distance(msg) if msg.found else None
        with self._lock:
            if self.image_size is None:
                rospy.logwarn_throttle(5.0, f"{NODE}: no camera_info yet: the wrist holds")
                return
            obs = Observation(found=msg.found, gripper_angle=msg.gripper_angle, is_round=msg.is_round,
                              centroid=(msg.centroid.x, msg.centroid.y), area=float(msg.area),
                              bbox_size=(float(msg.bbox.width), float(msg.bbox.height)),
                              image_size=self.image_size, distance=distance)
            reason = self.auto.observe(obs, self.joints.at(t, self.cfg["joint_tolerance"]), t)
        if reason == "no_joints":
            rospy.logwarn_throttle(5.0, f"{NODE}: no {self.cfg['wrist_joint']} angle at a frame's stamp")

    # --------------------------------------------------------------------- output
    def _on_timer(self, _event):
        now = rospy.get_time()
        with self._lock:
            if (self.auto.paused and self._grasp_seen_t is not None
                    and now - self._last_status_t > self.cfg["grasp_status_timeout"]):
                rospy.logwarn(f"{NODE}: the grasp action's status stopped: following again")
                self._grasp_seen_t = None
                self.auto.set_paused(False)
            out = self.auto.command(self.joints.latest(), now, self.dt)
        if out.setpoint is not None:
            self.wrist_pub.publish(Float64(data=out.setpoint))
        elif out.cancel:
            self.wrist_pub.publish(Float64(data=math.nan))
        state = AutoWristState(enabled=self.auto.enabled, tracking=out.tracking, reason=out.reason,
                               target=out.target, error=out.error, gripper_angle=out.gripper_angle,
                               frames=out.frames)
        state.header.stamp = rospy.Time.now()
        state.header.frame_id = self.cfg["camera_frame"]
        self.state_pub.publish(state)

    def shutdown(self):
        """Cancel our wrist target (unless a grasp owns the wrist)."""
        if not self.auto.paused:
            self.wrist_pub.publish(Float64(data=math.nan))


def main():
    rospy.init_node(NODE)
    try:
        node = AutoWristNode()
    except ValueError as err:
        rospy.logfatal(f"{NODE}: {err}")
        raise SystemExit(1) from err
    rospy.on_shutdown(node.shutdown)
    rospy.spin()
