"""gaze_teleop_node: look at an object on the table, the arm goes there, a confirm grasps it.

The rules are ROS-free: fixations by :class:`fastorient.gaze.fixation.FixationDetector` (I-DT),
the reach and the confirm by :class:`fastorient.gaze.reach.GazeReach`; this node converts
messages and sends what they decide. The wrist is never this node's: its twists have no rotation
about the optical axis (the automatic wrist control turns the wrist while the camera moves, the
grasp supervisor during the grasp).

Subscribes
    gaze_point    geometry_msgs/PointStamped in ``~world_frame`` (gaze_node): the gaze on the
                  table; a point in another frame is rejected with a warning, a non-finite one
                  or one older than the last is dropped
    blink         std_msgs/Header (gaze_node): blinks, for ``~confirm`` double_blink
    confirm       std_msgs/Empty: the confirm button, for ``~confirm`` button
    orientation   fastorient/Orientation (fastorient_node on the wrist camera): the target in
                  view, to centre on it and to check that there is an object to grasp
    camera_info   sensor_msgs/CameraInfo: the wrist camera's K and image size
    tf            ``~world_frame`` -> ``~camera_frame``: the camera's pose (older than
                  ``~tf_timeout``: the arm holds still)

Publishes
    camera_twist  geometry_msgs/TwistStamped in ``~camera_frame`` (to arm_bridge_node) at
                  ``~rate`` while moving; one zero twist when it stops; nothing while a grasp runs
    ~state        std_msgs/String (latched): ``<state>: <reason>`` (idle, reaching, hovering,
                  holding, grasping, cancelling)
    ~fixation     geometry_msgs/PointStamped: each fixation's centre when it starts
    ~target       geometry_msgs/PointStamped: where the camera is going

Action client ``~grasp_action`` (fastorient/GraspAction): a confirm on an object at the image
centre sends a goal; a new look elsewhere while it is in ORIENT or SERVO cancels it.

Parameters: :data:`PARAMS` and every :class:`~fastorient.gaze.reach.ReachConfig` field under its
own name (config/gaze.yaml lists them with their defaults).
"""
import collections
import dataclasses
import threading

import actionlib
import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PointStamped, TwistStamped
from sensor_msgs.msg import CameraInfo
from std_msgs.msg import Empty, Header, String

from fastorient.gaze.fixation import FixationConfig, FixationDetector
from fastorient.gaze.reach import CONFIRM_MODES, GazeReach, ReachConfig
from fastorient.msg import GraspAction, GraspGoal, Orientation
from fastorient.ros.camera_info_conversion import intrinsics_from_camera_info
from fastorient.ros.node_params import Param, non_negative, one_of, positive, read_params
from fastorient.ros.pose_conversion import quaternion_to_rot

NODE = "gaze_teleop_node"
_REACH = ReachConfig()
_FIX = FixationConfig()

#: The node's own parameters; ReachConfig's come from :data:`REACH_PARAMS`.
PARAMS = {
    "world_frame": Param("world", str, doc="the frame gaze_point must be in (and tf's parent)"),
    "camera_frame": Param("wrist_camera_optical_frame", str, doc="the wrist camera's optical frame"),
    "rate": Param(30.0, float, positive, "[Hz] control ticks and camera_twist while moving"),
    "tf_timeout": Param(0.25, float, positive, "[s] an older camera pose holds the arm still"),
    "grasp_action": Param("grasp", str, doc="the grasp supervisor's action"),
    "grasp_timeout": Param(0.0, float, non_negative, "[s] the goal's timeout; 0 = the supervisor's"),
    "fixation_max_dispersion": Param(_FIX.max_dispersion, float, positive,
                                     "[m] I-DT: largest distance between two samples of a fixation"),
    "fixation_min_duration": Param(_FIX.min_duration, float, positive, "[s] I-DT: shortest fixation"),
    "fixation_max_gap": Param(_FIX.max_gap, float, positive, "[s] samples further apart end a fixation"),
}
_DOCS = {
    "approach_height": "[m] the camera goes this far above the look",
    "max_speed": "[m/s] top camera speed", "gain": "[1/s] speed per metre to go",
    "max_angular": "[rad/s] top levelling rate", "angular_gain": "[1/s] levelling rate per radian of tilt",
    "level": "turn the optical axis straight down on the way",
    "arrive_tolerance": "[m] the camera is there this close", "arrive_tilt": "[rad] and this level",
    "same_radius": "[m] fixations this close are one look", "retarget_time": "[s] a look this long is the target",
    "max_gap": "[s] between fixations of one look", "confirm": "dwell | double_blink | button",
    "dwell_time": "[s] dwell after arriving that confirms", "double_blink_window": "[s] two blinks within this",
    "centre_radius": "[half-heights] FastOrient's target this close to the image centre: an object to grasp",
    "capture_radius": "[half-heights] a target this close is centred", "max_centring": "[m] by at most this",
    "object_height": "[m] a target's centre above the table (for centring)",
    "cancel_radius": "[m] a new look this far from the grasped place before GRASP cancels",
    "gaze_timeout": "[s] no gaze this long: arm still", "detection_timeout": "[s] an older FastOrient result does not count",
}
REACH_PARAMS = {
    f.name: Param(getattr(_REACH, f.name), type(getattr(_REACH, f.name)),
                  one_of(*CONFIRM_MODES) if f.name == "confirm" else None, _DOCS.get(f.name, ""))
    for f in dataclasses.fields(ReachConfig)
}


class GazeTeleopNode:
    """Subscriptions, the control timer and the grasp client; the rules live in GazeReach.

    Raises:
        ValueError: a bad parameter (the message names it).
    """

    def __init__(self):
        cfg = read_params(PARAMS, rospy.get_param, NODE, rospy.loginfo)
        reach_values = read_params(REACH_PARAMS, rospy.get_param, NODE, rospy.loginfo)
        self.cfg = cfg
        self.reach = GazeReach(ReachConfig(**reach_values))
        self.fixations = FixationDetector(FixationConfig(cfg["fixation_max_dispersion"],
                                                         cfg["fixation_min_duration"], cfg["fixation_max_gap"]))
        self._lock = threading.Lock()
        self._events = collections.deque()   # actionlib's callbacks only queue (see teleop_node)
        self._camera = None                  # (K 3x3, width, height)
        self._last_gaze_t = None
        self._state = None
        self._goal_active = False
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.twist_pub = rospy.Publisher("camera_twist", TwistStamped, queue_size=1)
        self.state_pub = rospy.Publisher("~state", String, queue_size=1, latch=True)
        self.fixation_pub = rospy.Publisher("~fixation", PointStamped, queue_size=10)
        self.target_pub = rospy.Publisher("~target", PointStamped, queue_size=1, latch=True)
        self.client = actionlib.SimpleActionClient(cfg["grasp_action"], GraspAction)
        self._last_target = None
        self._announced = None               # the start of the last fixation published
        rospy.Subscriber("gaze_point", PointStamped, self._on_gaze, queue_size=200)
        rospy.Subscriber("blink", Header, self._on_blink, queue_size=10)
        rospy.Subscriber("confirm", Empty, self._on_confirm, queue_size=10)
        rospy.Subscriber("orientation", Orientation, self._on_orientation, queue_size=1)
        rospy.Subscriber("camera_info", CameraInfo, self._on_camera_info, queue_size=1)
        self._publish_state("idle", "no look on the table yet")
        self.timer = rospy.Timer(rospy.Duration(1.0 / cfg["rate"]), self._tick)
        rospy.on_shutdown(self._on_shutdown)

    # ------------------------------------------------------------------ inputs
    def _on_gaze(self, msg):
        frame = msg.header.frame_id
        if frame != self.cfg["world_frame"]:
            rospy.logwarn_throttle(2.0, f"{NODE}: gaze_point in frame {frame!r} rejected: only "
                                        f"{self.cfg['world_frame']!r} is accepted")
            return
        p = np.array([msg.point.x, msg.point.y, msg.point.z])
        t = msg.header.stamp.to_sec() if not msg.header.stamp.is_zero() else rospy.get_time()
        if not np.all(np.isfinite(p)):
            rospy.logwarn_throttle(2.0, f"{NODE}: non-finite gaze_point dropped")
            return
        with self._lock:
            if self._last_gaze_t is not None and t < self._last_gaze_t:
                return   # out of order: the detector needs time to go forward
            self._last_gaze_t = t
            self.reach.gaze(t)
            for fix in self.fixations.add(t, p):
                self.reach.fixation(fix)
                if fix.ongoing and self._announced != fix.start:
                    self._announced = fix.start
                    out = PointStamped(header=Header(stamp=rospy.Time.from_sec(fix.start),
                                                     frame_id=self.cfg["world_frame"]))
                    out.point.x, out.point.y, out.point.z = (float(v) for v in fix.centroid)
                    self.fixation_pub.publish(out)

    def _on_blink(self, msg):
        with self._lock:
            self.reach.blink(msg.stamp.to_sec() if not msg.stamp.is_zero() else rospy.get_time())

    def _on_confirm(self, _msg):
        with self._lock:
            self.reach.button(rospy.get_time())

    def _on_camera_info(self, msg):
        intr = intrinsics_from_camera_info(msg, NODE)  # K 3x3, finite, fx, fy > 0, size > 0
        if intr is None:
            return
        with self._lock:
            self._camera = (np.array(msg.K, float).reshape(3, 3), msg.width, msg.height)

    def _on_orientation(self, msg):
        with self._lock:
            camera = self._camera
        t = msg.header.stamp.to_sec() if not msg.header.stamp.is_zero() else rospy.get_time()
        if camera is None:
            rospy.logwarn_throttle(5.0, f"{NODE}: no camera_info yet: FastOrient's results are not used")
            return
        k, _, h = camera
        if not msg.found:
            with self._lock:
                self.reach.detection(t, False)
            return
        u, v = msg.centroid.x, msg.centroid.y
        offset = ((u - k[0, 2]) / (h / 2.0), (v - k[1, 2]) / (h / 2.0))
        pose = self._pose(msg.header.stamp)
        origin = direction = None
        if pose is not None:
            origin, rot = pose
            direction = rot @ np.array([(u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1], 1.0])
        with self._lock:
            self.reach.detection(t, True, offset, origin, direction)

    def _pose(self, stamp=None):
        """The camera's (position, rotation) in the world frame, None when unknown or too old."""
        world, camera = self.cfg["world_frame"], self.cfg["camera_frame"]
        try:
            if stamp is not None and not stamp.is_zero() and \
                    self.tf_buffer.can_transform(world, camera, stamp, rospy.Duration(0.02)):
                ts = self.tf_buffer.lookup_transform(world, camera, stamp)
            else:
                ts = self.tf_buffer.lookup_transform(world, camera, rospy.Time(0))
                if (rospy.Time.now() - ts.header.stamp).to_sec() > self.cfg["tf_timeout"]:
                    return None
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException):
            return None
        tr, q = ts.transform.translation, ts.transform.rotation
        return np.array([tr.x, tr.y, tr.z]), quaternion_to_rot((q.x, q.y, q.z, q.w))

    # ------------------------------------------------------------------ control
    def _tick(self, _event):
        pose = self._pose()
        with self._lock:
            self._drain_events()
            now = rospy.get_time()
            if pose is None and self.reach.state in ("reaching", "hovering"):
                rospy.logwarn_throttle(2.0, f"{NODE}: no camera pose from tf ({self.cfg['world_frame']} -> "
                                            f"{self.cfg['camera_frame']}) within {self.cfg['tf_timeout']:g} s: "
                                            "arm still")
            cmd = self.reach.update(now, *(pose if pose is not None else (None, None)))
            if cmd.twist is not None:
                self._publish_twist(cmd.twist)
            if cmd.start_grasp:
                self._start_grasp()
            if cmd.cancel_grasp and self._goal_active:
                rospy.loginfo(f"{NODE}: {cmd.reason}")
                self.client.cancel_goal()
            self._publish_state(cmd.state, cmd.reason)
            if cmd.target is not None and (self._last_target is None or
                                           np.linalg.norm(cmd.target - self._last_target) > 0.002):
                self._last_target = cmd.target.copy()
                out = PointStamped(header=Header(stamp=rospy.Time.now(), frame_id=self.cfg["world_frame"]))
                out.point.x, out.point.y, out.point.z = (float(v) for v in cmd.target)
                self.target_pub.publish(out)

    def _publish_twist(self, twist):
        msg = TwistStamped()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.cfg["camera_frame"]
        (msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z,
         msg.twist.angular.x, msg.twist.angular.y, msg.twist.angular.z) = twist
        self.twist_pub.publish(msg)

    def _publish_state(self, state, reason):
        line = f"{state}: {reason}"
        if line != self._state:
            if self._state is None or state != self._state.split(":")[0]:
                rospy.loginfo(f"{NODE}: {line}")
            self._state = line
            self.state_pub.publish(String(data=line))

    def _start_grasp(self):
        if not self.client.wait_for_server(rospy.Duration(0.2)):
            rospy.logerr(f"{NODE}: a grasp was confirmed but no action server answers on "
                         f"{rospy.resolve_name(self.cfg['grasp_action'])} (is grasp_supervisor running?)")
            self.reach.grasp_done(rospy.get_time(), False)
            return
        rospy.loginfo(f"{NODE}: grasp confirmed: sending a goal to {rospy.resolve_name(self.cfg['grasp_action'])}")
        self._goal_active = True
        self.client.send_goal(GraspGoal(timeout=self.cfg["grasp_timeout"]),
                              done_cb=lambda status, result: self._events.append(("done", status, result)),
                              feedback_cb=lambda fb: self._events.append(("feedback", fb.stage, None)))

    def _drain_events(self):
        while self._events:
            kind, value, result = self._events.popleft()
            if kind == "feedback":
                self.reach.grasp_feedback(value)
            else:
                self._goal_active = False
                success = bool(result is not None and result.success)
                rospy.loginfo(f"{NODE}: grasp ended (status {value}, success={success}"
                              + (f", stage {result.stage}: {result.message}" if result is not None else "") + ")")
                self.reach.grasp_done(rospy.get_time(), success)

    def _on_shutdown(self):
        self.timer.shutdown()
        with self._lock:
            if self.reach.state in ("reaching", "hovering"):
                self._publish_twist((0.0,) * 6)


def main():
    """Entry point of scripts/gaze_teleop_node."""
    rospy.init_node(NODE)
    try:
        GazeTeleopNode()
    except ValueError as err:
        rospy.logfatal(f"{NODE}: {err}")
        raise SystemExit(1)
    rospy.spin()


__all__ = ["GazeTeleopNode", "PARAMS", "REACH_PARAMS", "main"]
