"""camera_node: frames from a webcam, a video file or images -> image_raw + camera_info.

Topics (relative, so ``rosrun`` of this node and fastorient_node connect on ``image_raw``):

- ``image_raw`` (sensor_msgs/Image, ``~encoding`` rgb8 or bgr8), stamped when the frame was
  captured;
- ``camera_info`` (sensor_msgs/CameraInfo) with the same header, from the calibration file,
  scaled when frames are not the calibrated size.

A camera that is unplugged (or absent at start) is named with the reason at warning level
(``/dev/video9 does not exist (unplugged?)``) when it fails and whenever the reason changes, and
again every ``REMIND_PERIOD`` seconds while it stays away; it is retried every
``~retry_period`` seconds while the node stays up, and published again when it is back. A
missing or unreadable file source is a fatal error that names it.
"""
import threading

import cv2
import rospy
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Header

from fastorient.ros.camera_info import CalibrationError, load_calibration, to_camera_info
from fastorient.ros.frame_source import DeviceSource, EndOfSource, SourceError, open_source
from fastorient.ros.node_params import Param, non_negative, one_of, positive, read_params

DEFAULT_CALIBRATION = "package://fastorient/config/ps3eye_640x480.yaml"
#: [s] a device that stays unavailable is named again at warning level this often.
REMIND_PERIOD = 30.0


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
    "camera_info_url": Param("", str, doc="calibration URL (wins over ~calibration_file)"),
    "calibration_file": Param(DEFAULT_CALIBRATION, str, doc="ROS camera-calibration YAML"),
}


class CameraNode:
    """Reads private parameters, opens the source and publishes until shutdown.

    Raises:
        SourceError: a file source is missing or unreadable.
        CalibrationError: the calibration file is missing or malformed.
    """

    def __init__(self):
        cfg = read_params(PARAMS, rospy.get_param)
        self.source_spec, self.rate, self.loop = cfg["source"], cfg["rate"], cfg["loop"]
        self.frame_id, self.encoding = cfg["frame_id"], cfg["encoding"]
        self.width, self.height, self.fps = cfg["width"], cfg["height"], cfg["fps"]
        self.retry_period = cfg["retry_period"]
        self.calibration_file = cfg["camera_info_url"] or cfg["calibration_file"]

        self.calibration = load_calibration(self.calibration_file)
        self.source = open_source(self.source_spec, loop=self.loop, rate=self.rate or None,
                                  width=self.width, height=self.height, fps=self.fps)
        for path in sorted(getattr(self.source, "skipped", ())):
            rospy.logwarn("camera_node: skipping unreadable image %s", path)
        rospy.loginfo(
            "camera_node: source=%s (%s) rate=%s loop=%s frame_id=%s encoding=%s "
            "device mode=%dx%d@%.0f calibration=%s (%dx%d) retry_period=%.1f s",
            self.source_spec, self.source.kind, self.rate or "native", self.loop, self.frame_id,
            self.encoding, self.width, self.height, self.fps, self.calibration.path,
            self.calibration.width, self.calibration.height, self.retry_period)

        # A short publisher queue: a slow subscriber should get the newest frames, not old ones.
        self.image_pub = rospy.Publisher("image_raw", Image, queue_size=2)
        self.info_pub = rospy.Publisher("camera_info", CameraInfo, queue_size=2)
        self.published = 0
        self._info_cache = {}

    def _camera_info(self, width, height):
        if (width, height) not in self._info_cache:
            if (width, height) != (self.calibration.width, self.calibration.height):
                rospy.logwarn("camera_node: frames are %dx%d but %s is calibrated for %dx%d; "
                              "scaling the intrinsics", width, height, self.calibration.path,
                              self.calibration.width, self.calibration.height)
            self._info_cache[(width, height)] = to_camera_info(self.calibration, None, width, height)
        return self._info_cache[(width, height)]

    def publish(self, bgr, stamp):
        """Publish one BGR frame and its camera_info with the capture stamp."""
        header = Header(stamp=stamp, frame_id=self.frame_id)
        img = Image(header=header, height=bgr.shape[0], width=bgr.shape[1], encoding=self.encoding,
                    is_bigendian=0, step=bgr.shape[1] * 3)
        pixels = bgr if self.encoding == "bgr8" else cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
        img.data = pixels.tobytes()
        info = self._camera_info(img.width, img.height)
        info.header = header
        self.image_pub.publish(img)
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
