"""camera_node: frames from a webcam, a video file or images -> image_raw + camera_info.

Topics (relative, so ``rosrun`` of this node and fastorient_node connect on ``image_raw``):

- ``image_raw`` (sensor_msgs/Image, ``~encoding`` rgb8 or bgr8), stamped when the frame was
  captured;
- ``image_raw/compressed`` (sensor_msgs/CompressedImage, as image_transport's compressed plugin
  publishes it: format ``"<encoding>; jpeg compressed bgr8"``), when ``~compressed_format`` is
  jpeg (the default) or png; encoded only while someone subscribes, as image_transport does;
- ``camera_info`` (sensor_msgs/CameraInfo) with the same header, from the calibration,
  scaled when frames are not the calibrated size.

Calibration, camera_info_manager's conventions: ``~camera_info_url`` (``file://``,
``package://`` or a path; ``${NAME}`` = ``~camera_name``, ``${ROS_HOME}`` = ``$ROS_HOME`` or
``~/.ros``), else ``~calibration_file`` (the older name, same meaning), else
``file://${ROS_HOME}/camera_info/${NAME}.yaml``. A missing or unreadable calibration is a
warning, and camera_info is then uncalibrated (all-zero K, D, R, P, of the frame size).
The service ``set_camera_info`` (sensor_msgs/SetCameraInfo, what ``cameracalibrator.py``'s
commit calls) checks the CameraInfo, publishes it from the next frame on and writes it as a
calibration YAML at the URL; success=false with a status_message when it is invalid (then
nothing changes) or cannot be written (then it is used but not stored, as camera_info_manager).

A camera that is unplugged (or absent at start) is named with the reason at warning level
(``/dev/video9 does not exist (unplugged?)``) when it fails and whenever the reason changes, and
again every ``REMIND_PERIOD`` seconds while it stays away; it is retried every
``~retry_period`` seconds while the node stays up, and published again when it is back. A
missing or unreadable file source is a fatal error that names it.
"""
import threading

import cv2
import rospy
from sensor_msgs.msg import CameraInfo, CompressedImage, Image
from sensor_msgs.srv import SetCameraInfo, SetCameraInfoResponse
from std_msgs.msg import Header

from fastorient.ros.camera_info import (CalibrationError, calibration_from_camera_info, calibration_url,
                                        check_camera_name, expand_url, load_calibration, resolve_url,
                                        save_calibration, to_camera_info, uncalibrated)
from fastorient.ros.compressed_image import rgb_to_compressed
from fastorient.ros.frame_source import DeviceSource, EndOfSource, SourceError, open_source
from fastorient.ros.node_params import Param, non_negative, one_of, positive, read_params

#: [s] a device that stays unavailable is named again at warning level this often.
REMIND_PERIOD = 30.0


def _between(low, high):
    """A node_params check: an integer in low..high."""
    def check(value):
        if not low <= value <= high:
            raise ValueError(f"must be in {low}..{high}")
    return check


#: Private parameters (logged by camera_node's own start-up line, with what they resolved to).
PARAMS = {
    "source": Param("0", str, doc="V4L2 index or /dev/videoN, a video file, an image folder or a glob"),
    "rate": Param(0.0, float, non_negative, "[Hz] publish rate; 0 = the source's own pace"),
    "loop": Param(True, bool, doc="restart files and folders at their end"),
    "frame_id": Param("camera", str, doc="frame_id of the images"),
    "encoding": Param("rgb8", str, one_of("rgb8", "bgr8"), "rgb8 or bgr8"),
    "width": Param(640, int, positive, "mode asked from a device"),
    "height": Param(480, int, positive, "mode asked from a device"),
    "fps": Param(60.0, float, positive, "frame rate asked from a device"),
    "retry_period": Param(1.0, float, positive, "[s] between attempts to reopen a lost device"),
    "camera_name": Param("camera", str, check_camera_name, "${NAME} in ~camera_info_url (camera_info_manager's default)"),
    "camera_info_url": Param(None, str, doc="calibration URL; default file://${ROS_HOME}/camera_info/${NAME}.yaml"),
    "calibration_file": Param(None, str, doc="older name of ~camera_info_url (used when that is not set)"),
    "compressed_format": Param("jpeg", str, one_of("jpeg", "png", "none"), "image_raw/compressed codec; none = off"),
    "jpeg_quality": Param(80, int, _between(1, 100), "1..100 (image_transport's default 80)"),
    "png_level": Param(9, int, _between(0, 9), "0..9 (image_transport's default 9)"),
}


class CameraNode:
    """Reads private parameters, opens the source and publishes until shutdown.

    Raises:
        SourceError: a file source is missing or unreadable.
        CalibrationError: ~camera_info_url has an unknown ${...} substitution.
        ValueError: a bad parameter.
    """

    def __init__(self):
        cfg = read_params(PARAMS, rospy.get_param)
        self.source_spec, self.rate, self.loop = cfg["source"], cfg["rate"], cfg["loop"]
        self.frame_id, self.encoding = cfg["frame_id"], cfg["encoding"]
        self.width, self.height, self.fps = cfg["width"], cfg["height"], cfg["fps"]
        self.retry_period = cfg["retry_period"]
        self.camera_name, self.codec = cfg["camera_name"], cfg["compressed_format"]
        self.jpeg_quality, self.png_level = cfg["jpeg_quality"], cfg["png_level"]
        self.url = expand_url(calibration_url(cfg["camera_info_url"], cfg["calibration_file"]),
                              self.camera_name)
        self._calib_lock = threading.Lock()
        self.calibration = self._load_calibration()  # None = uncalibrated
        self.source = open_source(self.source_spec, loop=self.loop, rate=self.rate or None,
                                  width=self.width, height=self.height, fps=self.fps)
        for path in sorted(getattr(self.source, "skipped", ())):
            rospy.logwarn("camera_node: skipping unreadable image %s", path)
        rospy.loginfo(
            "camera_node: source=%s (%s) rate=%s loop=%s frame_id=%s encoding=%s "
            "device mode=%dx%d@%.0f camera_name=%s camera_info_url=%s (%s) compressed=%s "
            "(jpeg_quality %d, png_level %d) retry_period=%.1f s",
            self.source_spec, self.source.kind, self.rate or "native", self.loop, self.frame_id,
            self.encoding, self.width, self.height, self.fps, self.camera_name, self.url,
            "uncalibrated" if self.calibration is None else
            f"{self.calibration.width}x{self.calibration.height}", self.codec, self.jpeg_quality,
            self.png_level, self.retry_period)

        # A short publisher queue: a slow subscriber should get the newest frames, not old ones.
        self.image_pub = rospy.Publisher("image_raw", Image, queue_size=2)
        self.compressed_pub = None
        if self.codec != "none":  # image_transport's name: the base topic, resolved, + /compressed
            self.compressed_pub = rospy.Publisher(rospy.resolve_name("image_raw") + "/compressed",
                                                  CompressedImage, queue_size=2)
        self.info_pub = rospy.Publisher("camera_info", CameraInfo, queue_size=2)
        self.published = 0
        self._info_cache = {}
        self.info_srv = rospy.Service("set_camera_info", SetCameraInfo, self._set_camera_info)

    # ------------------------------------------------------------ calibration
    def _load_calibration(self):
        """The calibration at self.url, or None (a warning) when it is missing or unreadable."""
        try:
            calib = load_calibration(self.url)
        except CalibrationError as err:
            rospy.logwarn("camera_node: %s; publishing an uncalibrated camera_info (all zeros) until "
                          "one is set (set_camera_info, e.g. cameracalibrator.py's commit)", err)
            return None
        if calib.camera_name and calib.camera_name != self.camera_name:
            rospy.logwarn("camera_node: %s is for camera %r, this is %r (~camera_name)", calib.path,
                          calib.camera_name, self.camera_name)
        return calib

    def _set_camera_info(self, req):
        """sensor_msgs/SetCameraInfo: check, use from the next frame, and store at the URL."""
        try:
            calib = calibration_from_camera_info(req.camera_info, self.camera_name)
            calib.path = resolve_url(self.url)
        except CalibrationError as err:
            rospy.logerr("camera_node: set_camera_info refused: %s", err)
            return SetCameraInfoResponse(success=False, status_message=f"invalid camera info: {err}")
        with self._calib_lock:
            self.calibration = calib
            self._info_cache.clear()
        try:
            path = save_calibration(self.url, calib)
        except CalibrationError as err:
            rospy.logerr("camera_node: set_camera_info: %s (the calibration is used, not stored)", err)
            return SetCameraInfoResponse(success=False, status_message=f"Error storing camera calibration: {err}")
        rospy.loginfo("camera_node: new calibration (%dx%d, fx %.1f) stored in %s", calib.width, calib.height,
                      calib.K[0], path)
        return SetCameraInfoResponse(success=True, status_message=f"calibration stored in {path}")

    def _camera_info(self, width, height):
        with self._calib_lock:
            calib, info = self.calibration, self._info_cache.get((width, height))
            if info is None:
                if calib is None:
                    calib = uncalibrated(width, height, self.camera_name)
                elif (width, height) != (calib.width, calib.height):
                    rospy.logwarn("camera_node: frames are %dx%d but %s is calibrated for %dx%d; "
                                  "scaling the intrinsics", width, height, calib.path, calib.width, calib.height)
                info = self._info_cache[(width, height)] = to_camera_info(calib, None, width, height)
        return info

    # ------------------------------------------------------------ frames
    def publish(self, bgr, stamp):
        """Publish one BGR frame (raw, compressed if subscribed) and its camera_info with the capture stamp."""
        header = Header(stamp=stamp, frame_id=self.frame_id)
        img = Image(header=header, height=bgr.shape[0], width=bgr.shape[1], encoding=self.encoding,
                    is_bigendian=0, step=bgr.shape[1] * 3)
        rgb = None if self.encoding == "bgr8" else cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
        img.data = (bgr if rgb is None else rgb).tobytes()
        info = self._camera_info(img.width, img.height)
        info.header = header
        self.image_pub.publish(img)
        if self.compressed_pub is not None and self.compressed_pub.get_num_connections() > 0:
            try:
                rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB) if rgb is None else rgb
                self.compressed_pub.publish(rgb_to_compressed(rgb, header, self.codec, self.jpeg_quality,
                                                              self.png_level, self.encoding))
            except ValueError as err:  # a failed encoding must not stop the raw frames
                rospy.logerr_throttle(5.0, "camera_node: cannot compress a frame: %s" % err)
        self.info_pub.publish(info)
        self.published += 1

    def _wait_for_device(self):
        """Reopen a lost device every retry_period until it is back or the node shuts down.

        The device and why it cannot be opened are logged at warning level on the first failure,
        whenever the reason changes, and every REMIND_PERIOD seconds while it stays away.
        """
        src = self.source
        if src.reason and src.reason != "not opened yet":  # lost while running
            rospy.logwarn("camera_node: camera %s lost: %s", src.name, src.reason)
        last_reason, last_warned = None, None
        while not rospy.is_shutdown():
            if src.open():
                mode = src.mode()
                rospy.loginfo("camera_node: camera %s is open (%dx%d at %.0f Hz)", src.name, *mode)
                return True
            now = rospy.get_time()
            if src.reason != last_reason or now - last_warned >= REMIND_PERIOD:
                rospy.logwarn("camera_node: camera %s unavailable: %s; retrying every %.1f s",
                              src.name, src.reason, self.retry_period)
                last_reason, last_warned = src.reason, now
            else:
                rospy.logdebug("camera_node: %s still unavailable: %s", src.name, src.reason)
            rospy.sleep(self.retry_period)
        return False

    def run(self):
        """Capture and publish until shutdown (or the end of a non-looping file source)."""
        src = self.source
        rate = self.rate or src.native_rate
        pacer = rospy.Rate(rate) if rate else None
        while not rospy.is_shutdown():
            if isinstance(src, DeviceSource) and src.lost:
                if not self._wait_for_device():
                    break
            try:
                frame = src.read()
            except EndOfSource:
                rospy.loginfo("camera_node: end of %s after %d frames (~loop is false); "
                              "no more frames", src.name, self.published)
                break
            except SourceError as err:
                rospy.logerr("camera_node: %s", err)
                break
            stamp = rospy.Time.now()  # the capture time: read() returned the newest frame
            if frame is None:
                continue  # a lost device: the next turn logs it and retries
            try:
                self.publish(frame, stamp)
            except rospy.ROSException:  # the topics close on shutdown
                break
            if pacer is not None:
                try:
                    pacer.sleep()
                except rospy.ROSInterruptException:
                    break
        src.release()


def main():
    """Entry point of scripts/camera_node.

    Capture runs in its own thread and the main thread only spins: rospy's SIGINT handler runs
    in the main thread, and if it interrupted a publish() there it could wait on a lock that
    publish() holds (a node that published from its main loop sometimes needed SIGKILL).
    """
    rospy.init_node("camera_node")
    try:
        node = CameraNode()
    except (SourceError, CalibrationError, ValueError) as err:
        rospy.logfatal("camera_node: %s", err)
        raise SystemExit(1)
    threading.Thread(target=node.run, name="capture", daemon=True).start()
    rospy.spin()  # also keeps the node up after a non-looping source ended
