"""arm_bridge_node: camera twists and wrist targets -> ur_robot_driver joint velocities.

The interface of a real UR arm (ur_robot_driver): ``joint_states`` in, the velocity controller's
``joint_group_vel_controller/command`` out. This node only reads parameters, converts messages
and calls :class:`fastorient.control.arm_bridge.ArmBridge` (the rules, limits and statuses are
there, unit-tested without ROS) on the chain ``~base_frame`` -> ``~camera_frame`` of the URDF.

Topics:
    joint_states        sensor_msgs/JointState in: the ``~joints`` picked by name (others,
                        e.g. the fingers, ignored);
    camera_twist        geometry_msgs/TwistStamped in: twist of the camera origin in
                        ``~camera_frame`` (optical: x right, y down, z forward) or frame "";
                        m/s, rad/s; held for ``~twist_timeout`` s after it arrives;
    wrist_command       std_msgs/Float64 in: wrist_3 target (rad); NaN cancels it;
    joint_group_vel_controller/command
                        std_msgs/Float64MultiArray out at ``~rate``: 6 joint velocities (rad/s)
                        in ``~joints`` order; zeros when there is nothing to do;
    ~status             std_msgs/String out, latched, on change: the bridge's status (see
                        arm_bridge), plus "no joint_states"; a reason follows in parentheses.

A bad message (non-finite, wrong frame, over the caps, wrist target out of range) is logged
(throttled) and stops everything: zero velocities until the next valid command. No fresh
joint_states for ``~joint_states_timeout`` s stops everything too. On shutdown one zero command
is published.

Parameters: :data:`PARAMS` (every BridgeConfig field, plus the node's own), all logged at
start-up; ``config/arm_bridge.yaml`` lists them with their defaults.
"""
from __future__ import annotations

import threading
from pathlib import Path

import numpy as np
import rospy
from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, String

from fastorient.control.arm_bridge import ArmBridge, BridgeConfig
from fastorient.control.arm_kinematics import ArmChain
from fastorient.ros.node_params import Param, non_negative, numbers, positive, read_params

NODE = "arm_bridge_node"
#: ur_robot_driver's joint names, in the order of joint_group_vel_controller.
UR_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
             "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")


def _non_empty(value) -> None:
    if not value:
        raise ValueError("must not be empty")


def _joint_names(value) -> None:
    if not value or not all(isinstance(v, str) and v for v in value) \
            or len(set(value)) != len(value):
        raise ValueError("must be a list of distinct joint names")


def _fraction(value) -> None:
    if not 0 < value <= 1:
        raise ValueError("must be in (0, 1]")


_C = BridgeConfig()
#: Private parameters: the node's own, then every BridgeConfig field (same defaults).
PARAMS = {
    "rate": Param(100.0, float, positive, "[Hz] joint velocity commands"),
    "robot_description": Param("robot_description", str, _non_empty,
                               "name of the parameter holding the URDF XML"),
    "base_frame": Param("base_link", str, _non_empty, "root of the chain"),
    "camera_frame": Param("wrist_camera_optical_frame", str, _non_empty,
                          "tip of the chain; twists must be stamped in it (or \"\")"),
    "joints": Param(list(UR_JOINTS), list, _joint_names, "command order"),
    "joint_states_timeout": Param(0.2, float, positive, "[s] no fresh joint_states: stop"),
    "twist_timeout": Param(_C.twist_timeout, float, positive, "[s] twist watchdog"),
    "damping": Param(_C.damping, float, positive, "damped least squares lambda"),
    "max_linear": Param(_C.max_linear, float, positive, "[m/s] faster twists are refused"),
    "max_angular": Param(_C.max_angular, float, positive, "[rad/s] faster twists are refused"),
    "velocity_scale": Param(_C.velocity_scale, float, _fraction,
                            "fraction of the URDF velocity limits"),
    "joint_margin": Param(_C.joint_margin, float, non_negative,
                          "[rad] no motion toward a limit this close"),
    "singularity_threshold": Param(_C.singularity_threshold, float, non_negative,
                                   "smallest singular value: stop below, slow below 2x"),
    "workspace_min": Param(list(_C.workspace_min), list, numbers(3), "[m] tip box, base frame"),
    "workspace_max": Param(list(_C.workspace_max), list, numbers(3), "[m]"),
    "wrist_gain": Param(_C.wrist_gain, float, positive, "[1/s] wrist_3 target gain"),
    "wrist_max_speed": Param(_C.wrist_max_speed, float, positive, "[rad/s] toward a target"),
    "wrist_tolerance": Param(_C.wrist_tolerance, float, positive, "[rad] target reached"),
}
_CONFIG_FIELDS = tuple(BridgeConfig.__dataclass_fields__)


def bridge_config(values: dict) -> BridgeConfig:
    """The BridgeConfig from :func:`read_params` output (lists become tuples)."""
    return BridgeConfig(**{k: tuple(values[k]) if isinstance(values[k], list) else values[k]
                           for k in _CONFIG_FIELDS})


def pick_joints(names, positions, wanted) -> np.ndarray:
    """The positions of ``wanted`` (in that order) from a JointState's names and positions.

    Raises:
        ValueError: a wanted joint is missing (or has no position).
    """
    pos = dict(zip(names, positions))
    missing = [n for n in wanted if n not in pos]
    if missing:
        raise ValueError(f"joint_states lacks {', '.join(missing)}")
    return np.array([pos[n] for n in wanted], dtype=float)


def status_line(status: str, reason: str) -> str:
    """What ``~status`` shows: the status, and the reason in parentheses when there is one."""
    return f"{status} ({reason})" if reason else status


def package_urdf() -> Path:
    """The package's urdf/ur10_gripper.urdf (through rospkg, else next to this source tree)."""
    try:
        import rospkg
        return Path(rospkg.RosPack().get_path("fastorient")) / "urdf" / "ur10_gripper.urdf"
    except Exception:  # rospkg missing or the package not on ROS_PACKAGE_PATH
        return Path(__file__).resolve().parents[3] / "urdf" / "ur10_gripper.urdf"


class ArmBridgeNode:
    """Subscriptions, the command timer and the status; the rules live in ArmBridge.

    Raises:
        ValueError: a bad parameter or URDF (the message says which).
    """

    def __init__(self):
        cfg = read_params(PARAMS, rospy.get_param, NODE, rospy.loginfo)
        self.cfg = cfg
        name = cfg["robot_description"]
        if rospy.has_param(name):
            source = rospy.get_param(name)
        else:
            source = str(package_urdf())
            rospy.logwarn(f"{NODE}: parameter {name!r} not set: using {source}")
        joints = list(cfg["joints"])
        chain = ArmChain.from_urdf(source, base=cfg["base_frame"], tip=cfg["camera_frame"],
                                   n_joints=len(joints))
        if set(joints) != set(chain.joint_names):
            raise ValueError(f"~joints {joints} are not the chain's joints "
                             f"{list(chain.joint_names)}")
        self.chain = chain
        self.bridge = ArmBridge(chain, bridge_config(cfg))
        self._out = [chain.joint_names.index(n) for n in joints]  # chain -> ~joints order
        self._zero = [0.0] * len(joints)
        self._lock = threading.Lock()
        self._q, self._t_q = None, None
        self._status = None
        self._closed = False
        self.cmd_pub = rospy.Publisher("joint_group_vel_controller/command", Float64MultiArray,
                                       queue_size=1)
        self.status_pub = rospy.Publisher("~status", String, queue_size=1, latch=True)
        rospy.Subscriber("joint_states", JointState, self._on_joints, queue_size=1,
                         tcp_nodelay=True)
        rospy.Subscriber("camera_twist", TwistStamped, self._on_twist, queue_size=1,
                         tcp_nodelay=True)
        rospy.Subscriber("wrist_command", Float64, self._on_wrist, queue_size=1)
        self._timer = rospy.Timer(rospy.Duration(1.0 / cfg["rate"]), self._tick)
        rospy.on_shutdown(self._on_shutdown)
        rospy.loginfo(f"{NODE}: chain {cfg['base_frame']} -> {cfg['camera_frame']}, joints "
                      f"{', '.join(chain.joint_names)}")

    # -------------------------------------------------------------- inputs
    def _on_joints(self, msg):
        try:
            q = pick_joints(msg.name, msg.position, self.chain.joint_names)
        except ValueError as err:
            rospy.logerr_throttle(2.0, f"{NODE}: {err}")
            return
        with self._lock:
            self._q, self._t_q = q, rospy.get_time()

    def _on_twist(self, msg):
        t, a = msg.twist.linear, msg.twist.angular
        frame = msg.header.frame_id
        with self._lock:
            try:
                if frame not in ("", self.cfg["camera_frame"]):
                    self.bridge.refuse(f"twist in frame {frame!r}: only "
                                       f"{self.cfg['camera_frame']!r} (or \"\") is accepted")
                self.bridge.command_twist((t.x, t.y, t.z, a.x, a.y, a.z), rospy.get_time())
            except ValueError as err:
                rospy.logerr_throttle(1.0, f"{NODE}: camera_twist refused: {err}; stopping")

    def _on_wrist(self, msg):
        with self._lock:
            try:
                self.bridge.command_wrist(msg.data, rospy.get_time())
            except ValueError as err:
                rospy.logerr_throttle(1.0, f"{NODE}: wrist_command refused: {err}; stopping")

    # ------------------------------------------------------------- outputs
    def _tick(self, _event):
        with self._lock:
            if self._closed:
                return
            now = rospy.get_time()
            timeout = self.cfg["joint_states_timeout"]
            if self._q is None or not 0 <= now - self._t_q <= timeout:
                self.bridge.stop("joint_states were missing: stopped")
                data = self._zero
                line = status_line("no joint_states", f"none for {timeout:g} s: stopped")
                rospy.logerr_throttle(2.0, f"{NODE}: no joint_states for {timeout:g} s: "
                                           "zero velocities")
            else:
                out = self.bridge.update(self._q, now)
                data = [float(out.qdot[i]) for i in self._out]
                line = status_line(out.status, out.reason)
            self.cmd_pub.publish(Float64MultiArray(data=data))
            if line != self._status:
                self._status = line
                self.status_pub.publish(String(data=line))
                rospy.loginfo(f"{NODE}: {line}")

    def _on_shutdown(self):
        self._timer.shutdown()
        with self._lock:  # a tick in progress finishes first; none publishes after this zero
            self._closed = True
            self.bridge.stop("shutdown")
            self.cmd_pub.publish(Float64MultiArray(data=self._zero))


def main():
    """Entry point of scripts/arm_bridge_node."""
    rospy.init_node(NODE)
    try:
        ArmBridgeNode()
    except ValueError as err:
        rospy.logfatal(f"{NODE}: {err}")
        raise SystemExit(1)
    rospy.spin()
