"""servo_node: the ViSP image-moment servo on FastOrient's target, as a ROS node.

For each wrist frame while enabled: FastOrient.detect (the library, same Params as
fastorient_node) gives the target's mask, and :class:`fastorient.control.servo_stage.ServoStage`
-- the SERVO stage of the grasp supervisor, the same code and defaults -- gives the camera twist,
published on ``camera_twist`` (for arm_bridge_node). The wrist is held (nothing turns about the
optical axis). A frame taken before the last twist was sent is skipped
(:func:`~fastorient.control.servo_stage.shows_last_twist`): with a camera that lags, the servo
slows down instead of overshooting.

The goal is set on the first frame with a target after enabling, from ``~depth`` (the
camera-to-target distance when enabled): the target centred and as close as its long axis still
fits ``~fit`` of the image, between ``~min_depth`` and ``~max_depth``.

It publishes a zero twist and disables itself when:
  - the servo has converged (status "converged"), or after ``~max_steps`` steps with the error
    below ``~accept_error`` ("good enough") or not ("not converged");
  - the target is not found in ``~lost_frames`` consecutive frames ("lost");
  - no fresh frame arrived for ``~stale_after`` s ("stale"; a frame whose stamp is older than
    that on arrival is dropped);
  - ``~timeout`` s passed since it was enabled ("timeout").

Topics: subscribes ``wrist_camera/image_raw``, ``wrist_camera/camera_info``; publishes
``camera_twist`` (geometry_msgs/TwistStamped, ~camera_frame) and ``~state``
(fastorient/ServoState, one per handled frame and on every change). Service ``~enable``
(std_srvs/SetBool). The grasp supervisor switches this node off while it runs a grasp (it runs
the same stage inside its state machine); this node is the servo for anyone else.
"""
import dataclasses
import threading

import numpy as np
import rospy
from geometry_msgs.msg import Twist, TwistStamped
from sensor_msgs.msg import CameraInfo, Image
from std_srvs.srv import SetBool, SetBoolResponse

from fastorient import FastOrient
from fastorient.control.servo_stage import ServoConfig, ServoStage, shows_last_twist
from fastorient.msg import ServoState
from fastorient.ros.camera_info_conversion import intrinsics_from_camera_info
from fastorient.ros.image_conversion import ImageRejected, image_to_rgb
from fastorient.ros.node_params import Param, positive, read_params
from fastorient.ros.param_conversion import field_names, params_from

_SERVO = ServoConfig()
#: Private parameters: every ServoConfig field (its default), then the node's own.
PARAMS = {
    **{f.name: Param(getattr(_SERVO, f.name), type(getattr(_SERVO, f.name)), doc="see ServoConfig")
       for f in dataclasses.fields(ServoConfig)},
    "enabled": Param(False, bool, doc="servo from the start"),
    "stale_after": Param(0.5, float, positive, "[s] no fresh frame for this long stops the servo"),
    "timeout": Param(12.0, float, positive, "[s] from enabling"),
    "depth": Param(0.20, float, positive, "[m] camera-to-target distance when enabled"),
    "camera_frame": Param("wrist_camera_optical_frame", str, doc="frame_id of the published twists"),
    "buff_size": Param(2 ** 24, int, positive, "[bytes] image subscriber buffer"),
}


class ServoNode:
    """Parameters, the enable service, and the servo step in the image callback.

    Raises:
        ValueError: a bad parameter (the message names it).
    """

    def __init__(self):
        cfg = read_params(PARAMS, rospy.get_param, "servo_node", rospy.loginfo)
        self.cfg = cfg
        self.servo_config = ServoConfig(**{f.name: cfg[f.name] for f in dataclasses.fields(ServoConfig)})
        lib_values = {k: rospy.get_param("~" + k) for k in field_names() if rospy.has_param("~" + k)}
        self.detector = FastOrient(params_from(lib_values))
        self.detector.warm_up()

        self._lock = threading.Lock()
        self._intrinsics = None
        self._stage = None
        self._enabled = False
        self._t_enabled = None
        self._last_fresh = None
        self._twist_sent = None
        self.twist_pub = rospy.Publisher("camera_twist", TwistStamped, queue_size=1)
        self.state_pub = rospy.Publisher("~state", ServoState, queue_size=5)
        rospy.Subscriber("wrist_camera/camera_info", CameraInfo, self._on_info, queue_size=1)
        rospy.Subscriber("wrist_camera/image_raw", Image, self._on_image, queue_size=1,
                         buff_size=int(cfg["buff_size"]), tcp_nodelay=True)
        rospy.Service("~enable", SetBool, self._srv_enable)
        self._timer = rospy.Timer(rospy.Duration(0.1), self._watchdog)
        if bool(cfg["enabled"]):
            self._set_enabled(True)

    # ------------------------------------------------------------- control
    def _srv_enable(self, req):
        self._set_enabled(bool(req.data))
        return SetBoolResponse(success=True, message="enabled" if req.data else "disabled")

    def _set_enabled(self, on, status="idle", message="", header=None):
        with self._lock:
            was = self._enabled
            self._enabled = on
            self._stage = None
            self._t_enabled = rospy.get_time() if on else None
            self._last_fresh = rospy.get_time() if on else None
            self._twist_sent = None
        if was or not on:
            self._send_zero()
        if was != on or not on:
            self._publish_state(header, status="servoing" if on else status, message=message)
        rospy.loginfo("servo_node: %s%s", "enabled" if on else "disabled", f" ({message})" if message else "")

    def _stop(self, status, message, header=None):
        self._set_enabled(False, status=status, message=message, header=header)

    def _watchdog(self, _event):
        if not self._enabled:
            return
        now = rospy.get_time()
        if now - self._t_enabled > self.cfg["timeout"]:
            self._stop("timeout", f"not converged after {self.cfg['timeout']:g} s")
        elif now - self._last_fresh > self.cfg["stale_after"]:
            self._stop("stale", f"no fresh frame for {self.cfg['stale_after']:g} s")

    # -------------------------------------------------------------- inputs
    def _on_info(self, msg):
        intr = intrinsics_from_camera_info(msg, "servo_node")
        if intr is not None:
            self._intrinsics = intr

    def _on_image(self, msg):
        if not self._enabled:
            return
        now = rospy.get_time()
        age = now - msg.header.stamp.to_sec()
        if age > self.cfg["stale_after"]:
            rospy.logwarn_throttle(2.0, f"servo_node: dropped a frame {age:.2f} s old")
            return
        try:
            rgb = image_to_rgb(msg)
        except ImageRejected as err:
            rospy.logerr_throttle(2.0, f"servo_node: image rejected: {err}")
            self._send_zero()
            return
        if self._intrinsics is None:
            rospy.logwarn_throttle(2.0, "servo_node: no camera_info yet: holding still")
            self._send_zero()
            return
        self._last_fresh = now
        if not shows_last_twist(msg.header.stamp.to_sec(), self._twist_sent):
            return   # taken before the last twist was sent: that twist is correcting it
        try:
            det = self.detector.detect(rgb)
        except ValueError as err:  # a frame FastOrient refuses (below its minimum size)
            rospy.logerr_throttle(2.0, f"servo_node: image rejected: {err}")
            self._send_zero()
            return
        try:
            if self._stage is None:
                self._stage = ServoStage(self.servo_config, self._intrinsics, self.cfg["depth"])
            step = self._stage.step(det)
        except (ValueError, RuntimeError) as err:  # no motion from what the servo cannot use
            self._send_zero()
            self._publish_state(msg.header, status="error", found=det.found, message=str(err))
            return
        if step.status == "servoing":
            self._send(step.twist)
            self._twist_sent = rospy.get_time()
            self._publish_state(msg.header, status="servoing", found=True, cmd=step.command, twist=step.twist)
            return
        self._send_zero()
        if not step.done:  # not seen this frame, or a mask ViSP could not use: hold still
            self._publish_state(msg.header, status="servoing" if step.status == "not seen" else step.status,
                                found=det.found, message=step.message)
            return
        status = "converged" if step.ok else step.status
        if step.command is not None:  # the last step's figures, then the stop (enabled false)
            self._publish_state(msg.header, status=status, found=det.found, converged=step.ok,
                                cmd=step.command, message=step.message)
        self._stop(status, step.message, msg.header)

    # ------------------------------------------------------------- outputs
    def _send(self, twist):
        msg = TwistStamped()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.cfg["camera_frame"]
        (msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z,
         msg.twist.angular.x, msg.twist.angular.y, msg.twist.angular.z) = map(float, twist)
        self.twist_pub.publish(msg)

    def _send_zero(self):
        self._send(np.zeros(6))

    def _publish_state(self, header, status, message="", found=False, converged=False, cmd=None,
                       twist=None):
        s = ServoState(enabled=self._enabled, found=found, converged=converged, status=status,
                       message=message)
        if header is not None:
            s.header = header
        else:
            s.header.stamp = rospy.Time.now()
        if cmd is not None:
            s.steps = int(cmd.steps)
            s.error = float(np.linalg.norm(np.asarray(cmd.error_vector)[:3]))
            s.depth_estimate = float(cmd.depth_estimate)
        if twist is not None:
            s.twist = Twist()
            (s.twist.linear.x, s.twist.linear.y, s.twist.linear.z,
             s.twist.angular.x, s.twist.angular.y, s.twist.angular.z) = map(float, twist)
        self.state_pub.publish(s)


def main():
    """Entry point of scripts/servo_node."""
    rospy.init_node("servo_node")
    try:
        ServoNode()
    except ValueError as err:
        rospy.logfatal("servo_node: %s", err)
        raise SystemExit(1)
    rospy.spin()
