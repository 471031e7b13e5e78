"""fastorient_node: image_raw -> FastOrient -> orientation, debug_image and the estimate service.

Subscribes ``image_raw`` (sensor_msgs/Image, rgb8 or bgr8) or, with ``~image_transport:
compressed`` (image_transport's parameter and values), ``image_raw/compressed``
(sensor_msgs/CompressedImage, JPEG or PNG, as image_transport's compressed plugin publishes it:
the base topic is resolved first, so a remap of ``image_raw`` carries over), with ``queue_size=1`` and a receive
buffer of ``~buff_size`` bytes (16 MB: several 640x480 frames). rospy reads up to buff_size bytes
per socket read and keeps only the newest complete message of what it read; with its default of
64 KB it reads one frame at a time and queue_size=1 never drops anything, so a slow detector
would fall ever further behind. Frames older than ``~max_age`` when they arrive are dropped and
counted (``dropped_stale``), and so are frames stamped more than ``~max_future`` ahead of the
node's clock (``dropped_future``: a camera with a wrong clock, or a forged stamp, must not
pass the age check). Compressed frames are checked against the same ages and counted in the same
statistics; one that cannot be decoded is a malformed image.

Publishes, for every frame it processes, ``orientation`` (fastorient/Orientation, same header as
the image); ``debug_image`` (the overlay, rgb8; drawn only while someone subscribes); and
``~statistics`` (fastorient/FrameStatistics, about once a second).

Offers ``estimate`` (fastorient/EstimateOrientation): Algorithm 1's loop over the next N fresh
frames, answered with FastOrient's axial median (``FastOrient.combine`` of the detections the
image callback made, kept without their masks: a 1000-frame request holds kilobytes, not
frames), or success=false with a message on a timeout or too few detections.

Every fastorient.Params field is a private parameter of the same name, logged at start-up and
changeable at run time with dynamic_reconfigure (cfg/FastOrient.cfg). A malformed image (or
one below FastOrient's minimum size, 32x32) is answered with found=false and a throttled error;
it never yields found=true.
"""
import collections
import dataclasses
import math
import threading
import time

import rospy
from dynamic_reconfigure.server import Server
from sensor_msgs.msg import Image

from fastorient import FastOrient
from fastorient.msg import FrameStatistics, Orientation
from fastorient.ros import image_topic, orientation_message
from fastorient.ros.compressed_image import TRANSPORTS, decoder_for
from fastorient.ros.node_params import Param, convert, one_of, positive, read_params
from fastorient.ros.param_conversion import field_names, params_from, to_ros_value
from fastorient.ros.image_conversion import DEFAULT_MAX_PIXELS, ImageRejected, rgb_to_image
from fastorient.srv import EstimateOrientation, EstimateOrientationResponse
from fastorient.vision.overlay import draw_overlay
from fastorient.vision.target_net import describe_network

#: Node parameters that are not fastorient.Params fields (also in cfg/FastOrient.cfg). The
#: estimate service's default frame count is Params.n_frames (the paper's 15).
#: The node's own parameters that dynamic_reconfigure may change at run time.
NODE_PARAMS = {
    "max_age": Param(0.5, float, positive, "[s] frames older than this on arrival are dropped as stale"),
    "max_pixels": Param(DEFAULT_MAX_PIXELS, int, positive, "larger images are rejected"),
    "estimate_timeout": Param(5.0, float, positive, "[s] the estimate service's timeout when the request says 0"),
}
#: Parameters read once at start-up.
STARTUP_PARAMS = {
    "buff_size": Param(2 ** 24, int, positive, "[bytes] image subscriber buffer (rospy's default drops no frames)"),
    "statistics_period": Param(1.0, float, positive, "[s] ~statistics period"),
    "max_future": Param(0.1, float, positive, "[s] frames stamped further ahead of this node's clock are dropped"),
    "image_transport": Param("raw", str, one_of(*TRANSPORTS), "raw: image_raw; compressed: image_raw/compressed"),
}
MAX_ESTIMATE_FRAMES = 1000
MAX_ESTIMATE_TIMEOUT = 3600.0  # [s] a longer request is a mistake (and overflows Event.wait)


class _Collector:
    """The detections of the frames gathered for one estimate request (without their masks)."""

    def __init__(self, n):
        self.n = n
        self.detections = []
        self.done = threading.Event()

    def add(self, detection):
        if len(self.detections) < self.n:
            self.detections.append(dataclasses.replace(detection, mask=None))
            if len(self.detections) >= self.n:
                self.done.set()


class FastOrientNode:
    """Reads private parameters, then converts, detects and publishes in the image callback.

    Raises:
        ValueError: a parameter is invalid at start-up (the message names it).
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._collectors = []
        node_values = {k: rospy.get_param("~" + k, spec.default) for k, spec in NODE_PARAMS.items()}
        self._apply_node_params(node_values)
        lib_values = {k: rospy.get_param("~" + k) for k in field_names() if rospy.has_param("~" + k)}
        self.params = params_from(lib_values)  # ValueError names a bad parameter
        self.fo = FastOrient(self.params)
        self.fo.warm_up()
        rospy.loginfo("fastorient_node: %s", self._describe())
        startup = read_params(STARTUP_PARAMS, rospy.get_param, "fastorient_node", rospy.loginfo)
        self.buff_size, self.stats_period = startup["buff_size"], startup["statistics_period"]
        self.max_future, self.transport = startup["max_future"], startup["image_transport"]

        self.stats = FrameStatistics()
        self._times = collections.deque(maxlen=1000)
        self._ages = collections.deque(maxlen=1000)
        self._last_seq = {}
        self._warned_zero_stamp = False

        self.orientation_pub = rospy.Publisher("orientation", Orientation, queue_size=10)
        self.debug_pub = rospy.Publisher("debug_image", Image, queue_size=1)
        self.stats_pub = rospy.Publisher("~statistics", FrameStatistics, queue_size=1, latch=True)
        # dynamic_reconfigure reads its start values from the parameter server and compares them
        # with its limits before our callback runs: give it the ROS form of what was parsed (a
        # YAML list [95, 125] becomes "95, 125"). It then calls _reconfigure once.
        # Likewise the node's own parameters: a YAML string such as "1e9" (YAML 1.1 reads it as
        # a string) would otherwise reach dynamic_reconfigure's clamp and crash it.
        for k in field_names():
            rospy.set_param("~" + k, to_ros_value(k, getattr(self.params, k)))
        for k in NODE_PARAMS:
            rospy.set_param("~" + k, getattr(self, k))
        from fastorient.cfg import FastOrientConfig

        self._reconfigure_server = Server(FastOrientConfig, self._reconfigure)
        self.estimate_srv = rospy.Service("estimate", EstimateOrientation, self._estimate)
        self._to_rgb = decoder_for(self.transport)  # both set before the first callback can run
        self._image_name = image_topic.topic_for("image_raw", self.transport)[0]
        self.image_sub = image_topic.subscribe("image_raw", self.transport, self._on_image, queue_size=1,
                                               buff_size=self.buff_size, tcp_nodelay=True)
        rospy.loginfo("fastorient_node: reading %s (%s)", self._image_name, self.transport)
        self._stats_timer = rospy.Timer(rospy.Duration(self.stats_period), self._publish_stats)

    # ---------------------------------------------------------------- parameters
    def _apply_node_params(self, values):
        """Check (ValueError naming the parameter) and apply ~max_age, ~max_pixels, ~estimate_timeout."""
        checked = {k: convert(k, spec, values[k]) for k, spec in NODE_PARAMS.items()}
        self.max_age, self.max_pixels = checked["max_age"], checked["max_pixels"]
        self.estimate_timeout = checked["estimate_timeout"]

    def _describe(self):
        node = ", ".join(f"{k}={getattr(self, k)}" for k in NODE_PARAMS)
        lib = ", ".join(f"{k}={getattr(self.params, k)!r}" for k in field_names())
        p = self.params
        net = (f"; the learned target's network {describe_network()}"
               if not p.paper and p.learned_cue and p.learned_target else "")
        return f"{node}; Params({lib}){net}"

    def _reconfigure(self, config, level):
        """dynamic_reconfigure callback: apply a new config, or keep the old one if it is bad.

        Returns the config as applied, in its ROS form (tuples as "a, b" strings, work_scale
        None as 0), which dynamic_reconfigure writes back to the parameter server.
        """
        try:
            params = params_from(config, self.params)
            fo = FastOrient(params)
            self._apply_node_params({k: config.get(k, getattr(self, k)) for k in NODE_PARAMS})
        except (ValueError, TypeError) as err:
            rospy.logerr("fastorient_node: rejected reconfiguration: %s; keeping the previous values", err)
            params = self.params
        else:
            with self._lock:
                changed = params != self.params
                self.params, self.fo = params, fo
            if changed:
                rospy.loginfo("fastorient_node: reconfigured: %s", self._describe())
        for k in field_names():
            config[k] = to_ros_value(k, getattr(self.params, k))
        for k in NODE_PARAMS:
            config[k] = getattr(self, k)
        return config

    # ---------------------------------------------------------------- frames
    def _count_superseded(self, msg):
        caller = getattr(msg, "_connection_header", {}).get("callerid", "")
        seq = msg.header.seq
        last = self._last_seq.get(caller)
        if last is not None and seq > last + 1:
            self.stats.superseded += seq - last - 1
        self._last_seq[caller] = seq

    def _on_image(self, msg):
        """Subscriber callback: validate, check age, detect, publish. Never raises."""
        self.stats.received += 1
        self._count_superseded(msg)
        header = msg.header
        now = rospy.Time.now()
        if header.stamp.is_zero():
            if not self._warned_zero_stamp:
                rospy.logwarn("fastorient_node: %s has zero stamps; ~max_age cannot be applied",
                              self._image_name)
                self._warned_zero_stamp = True
        else:
            age = (now - header.stamp).to_sec()
            if -age > self.max_future:
                self.stats.dropped_future += 1
                rospy.logwarn_throttle(5.0, "fastorient_node: dropped a frame stamped %.3f s in the future "
                                       "(> ~max_future %.3f s: a wrong camera clock, or use_sim_time without "
                                       "/clock?); %d so far" % (-age, self.max_future, self.stats.dropped_future))
                return
            self._ages.append(age)
            if age > self.max_age:
                self.stats.dropped_stale += 1
                rospy.logwarn_throttle(5.0, "fastorient_node: dropped stale frame (%.3f s old > max_age "
                                       "%.3f s); %d stale so far" % (age, self.max_age, self.stats.dropped_stale))
                return
        try:
            rgb = self._to_rgb(msg, self.max_pixels)
        except ImageRejected as err:
            self._reject(header, str(err))
            return
        fo = self.fo
        t0 = time.perf_counter()
        try:
            det = fo.detect(rgb)
        except ValueError as err:  # a frame the library refuses (below its minimum size)
            self._reject(header, str(err))
            return
        except Exception as err:  # the library must not take the node down with a bad frame
            self._reject(header, f"FastOrient failed on this frame: {err}")
            return
        self._times.append(time.perf_counter() - t0)
        out = orientation_message.from_detection(det, header)
        self.stats.processed += 1
        self.stats.found += int(out.found)
        self.orientation_pub.publish(out)
        with self._lock:
            for c in self._collectors:
                c.add(det)
        if self.debug_pub.get_num_connections() > 0:
            try:
                self.debug_pub.publish(rgb_to_image(draw_overlay(rgb, det), header))
                self.stats.debug_images += 1
            except Exception as err:  # a failed overlay must not stop orientations
                rospy.logerr_throttle(5.0, "fastorient_node: debug overlay failed: %s" % err)

    def _reject(self, header, reason):
        self.stats.rejected += 1
        rospy.logerr_throttle(5.0, "fastorient_node: rejected image (%d so far): %s"
                              % (self.stats.rejected, reason))
        self.orientation_pub.publish(orientation_message.not_found(header))

    def _publish_stats(self, _event=None):
        s = self.stats
        s.header.stamp = rospy.Time.now()
        times, ages = list(self._times), list(self._ages)
        self._times.clear()
        self._ages.clear()
        s.detect_time_mean = sum(times) / len(times) if times else 0.0
        s.detect_time_max = max(times) if times else 0.0
        s.age_mean = sum(ages) / len(ages) if ages else 0.0
        self.stats_pub.publish(s)

    # ---------------------------------------------------------------- service
    def _estimate(self, req):
        """Collect the next N fresh, valid frames and return FastOrient.estimate's result."""
        n = int(req.frames) or self.params.n_frames
        timeout = float(req.timeout) or self.estimate_timeout
        resp = EstimateOrientationResponse()
        if n > MAX_ESTIMATE_FRAMES or not (0 < timeout <= MAX_ESTIMATE_TIMEOUT):
            resp.success = False
            resp.message = (f"bad request: frames must be <= {MAX_ESTIMATE_FRAMES} and timeout 0 (the "
                            f"default) or in (0, {MAX_ESTIMATE_TIMEOUT:g}] s (got frames={req.frames}, "
                            f"timeout={req.timeout})")
            return resp
        collector = _Collector(n)
        with self._lock:
            self._collectors.append(collector)
        try:
            complete = collector.done.wait(timeout)
        finally:
            with self._lock:
                self._collectors.remove(collector)
        detections = list(collector.detections)
        if not complete:
            resp.success = False
            resp.message = (f"timeout after {timeout:.2f} s: {len(detections)} of {n} fresh frames "
                            "arrived (is image_raw publishing?)")
            resp.frames_used = 0
            return resp
        try:
            est = self.fo.combine(detections)
        except Exception as err:
            resp.success = False
            resp.message = f"FastOrient.estimate failed: {err}"
            return resp
        resp.frames_used = int(est.n_found)
        if not est.found:
            resp.success = False
            resp.message = f"too few detections: the target was found in {est.n_found} of {n} frames"
            return resp
        found = [d for d in est.detections if d.found]
        resp.success = True
        resp.object_angle = float(est.object_angle)
        resp.gripper_angle = float(est.gripper_angle)
        resp.spread = float(est.spread)
        resp.is_round = bool(found) and sum(bool(d.is_round) for d in found) * 2 > len(found)
        resp.message = (f"target found in {est.n_found} of {n} frames; object {math.degrees(est.object_angle):.1f} deg, "
                        f"spread {math.degrees(est.spread):.1f} deg")
        return resp


def main():
    """Entry point of scripts/fastorient_node."""
    rospy.init_node("fastorient_node")
    try:
        FastOrientNode()
    except ValueError as err:
        rospy.logfatal("fastorient_node: %s", err)
        raise SystemExit(1)
    rospy.spin()
