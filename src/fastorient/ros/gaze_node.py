"""gaze_node: an eye tracker's gaze on the table surface -> ``gaze_point`` in the world frame.

Sources (``~source``):

- ``pupil``: Pupil Capture's network API (:class:`fastorient.gaze.pupil.PupilClient`): Pupil
  Remote at ``~pupil_remote`` answers ``SUB_PORT``, the node subscribes to ``surface`` and keeps
  the Surface Tracker's surface ``~surface_name``;
- ``lsl``: a Lab Streaming Layer stream of type ``~lsl_type`` (``Gaze``, name ``~lsl_name`` or
  any) with x and y channels in surface coordinates (:class:`fastorient.gaze.lsl.LslGazeSource`).

Samples on the surface with confidence >= ``~min_confidence`` and not older than ``~max_age``
are mapped through ``~surface_corners`` (:class:`fastorient.gaze.surface.SurfaceMap`) onto the
table and published one by one, stamped when they were taken (the tracker's clock mapped onto
this node's: arrival time minus the sample's age).

Publishes
    gaze_point    geometry_msgs/PointStamped, frame ``~world_frame``: the gaze on the table
    gaze_surface  geometry_msgs/PointStamped, frame ``~surface_name``: the raw normalised gaze of
                  every sample of the surface (x, y = surface coordinates, origin bottom-left;
                  z = the tracker's confidence), accepted or not
    blink         std_msgs/Header: one per blink (a short confidence drop), stamped at its start
    ~status       std_msgs/String (latched): connecting, streaming, silent (no accepted sample
                  for ``~max_age``), with the source's address

A dead tracker (nothing arrives) publishes nothing, so nothing downstream moves; the client asks
for the port again after ``~reconnect_after`` s of silence and logs the reconnect. Parameters:
:data:`PARAMS` (config/gaze.yaml).
"""
import math
import time

import rospy
from geometry_msgs.msg import PointStamped
from std_msgs.msg import Header, String

from fastorient.gaze.blink import BlinkDetector
from fastorient.gaze.pupil import DEFAULT_REMOTE, parse_remote
from fastorient.gaze.stream import GazeStream
from fastorient.gaze.surface import SurfaceMap, corners_from
from fastorient.ros.node_params import Param, one_of, positive, read_params

NODE = "gaze_node"


def _corners(value):
    corners_from(value)


def _remote(value):
    parse_remote(value)


def _unit(value):
    if not (math.isfinite(value) and 0 <= value <= 1):
        raise ValueError("must be in [0, 1]")


#: Private parameters (config/gaze.yaml lists them with these defaults).
PARAMS = {
    "source": Param("pupil", str, one_of("pupil", "lsl"), "pupil (Pupil Capture's network API) or lsl"),
    "pupil_remote": Param(DEFAULT_REMOTE, str, _remote, "Pupil Remote's address, tcp://HOST:PORT"),
    "surface_name": Param("table", str, doc="the Surface Tracker's surface (Pupil source; '' = any)"),
    "surface_corners": Param(None, list, _corners,
                             "[m] the surface's corners in ~world_frame: bottom-left, bottom-right, "
                             "top-right, top-left (required)"),
    "world_frame": Param("world", str, doc="frame of ~surface_corners and of gaze_point"),
    "min_confidence": Param(0.6, float, _unit, "samples below this confidence are not used"),
    "max_age": Param(0.5, float, positive, "[s] older samples are stale and not used"),
    "reconnect_after": Param(2.0, float, positive, "[s] silent this long: ask for the port again and reconnect"),
    "request_timeout": Param(1.0, float, positive, "[s] Pupil Remote must answer SUB_PORT within this"),
    "retry_period": Param(1.0, float, positive, "[s] between connection attempts"),
    "lsl_type": Param("Gaze", str, doc="LSL source: the stream's type"),
    "lsl_name": Param("", str, doc="LSL source: the stream's name ('' = the first of its type)"),
    "blink_confidence": Param(0.3, float, _unit, "below this confidence the eye counts as closed"),
    "blink_min_duration": Param(0.05, float, positive, "[s] shortest blink"),
    "blink_max_duration": Param(0.5, float, positive, "[s] longest blink"),
}


class GazeNode:
    """Reads the parameters, opens the source; :meth:`spin` reads and publishes until shutdown.

    Raises:
        ValueError: a bad or missing parameter.
    """

    def __init__(self):
        cfg = read_params(PARAMS, rospy.get_param, NODE, rospy.loginfo)
        if cfg["surface_corners"] is None:
            raise ValueError("~surface_corners must be set: the surface's four corners [x, y, z] in "
                             f"{cfg['world_frame']!r} (bottom-left, bottom-right, top-right, top-left)")
        if cfg["blink_max_duration"] <= cfg["blink_min_duration"]:
            raise ValueError("~blink_max_duration must be larger than ~blink_min_duration")
        self.cfg = cfg
        self.surface = SurfaceMap(cfg["surface_corners"])
        blinks = BlinkDetector(low=cfg["blink_confidence"], high=max(cfg["min_confidence"], cfg["blink_confidence"]),
                               min_duration=cfg["blink_min_duration"], max_duration=cfg["blink_max_duration"])
        self.stream = GazeStream(self.surface, cfg["min_confidence"], cfg["max_age"], blinks)
        self.source = self._open_source(cfg)
        self.point_pub = rospy.Publisher("gaze_point", PointStamped, queue_size=50)
        self.raw_pub = rospy.Publisher("gaze_surface", PointStamped, queue_size=50)
        self.blink_pub = rospy.Publisher("blink", Header, queue_size=10)
        self.status_pub = rospy.Publisher("~status", String, queue_size=1, latch=True)
        self._status = None
        self._last_accepted = None
        self._set_status("connecting")
        c = self.surface.corners
        rospy.loginfo(f"{NODE}: surface {cfg['surface_name']!r} in {cfg['world_frame']}: "
                      f"bottom-left {c[0].round(3).tolist()}, top-right {c[2].round(3).tolist()}, "
                      f"{self.surface.area:.3f} m^2")

    def _log(self, level, text):
        (rospy.logwarn if level == "warn" else rospy.loginfo)(f"{NODE}: {text}")

    def _open_source(self, cfg):
        if cfg["source"] == "pupil":
            from fastorient.gaze.pupil import PupilClient
            self.where = cfg["pupil_remote"]
            return PupilClient(cfg["pupil_remote"], cfg["surface_name"],
                               request_timeout=cfg["request_timeout"],
                               reconnect_after=cfg["reconnect_after"], retry_period=cfg["retry_period"],
                               log=self._log)
        from fastorient.gaze.lsl import LslGazeSource
        self.where = f"LSL type {cfg['lsl_type']!r}" + (f" name {cfg['lsl_name']!r}" if cfg["lsl_name"] else "")
        return LslGazeSource(cfg["lsl_type"], cfg["lsl_name"], resolve_timeout=cfg["request_timeout"],
                             reconnect_after=cfg["reconnect_after"], log=self._log)

    def _set_status(self, status):
        if status != self._status:
            self._status = status
            self.status_pub.publish(String(data=f"{status}: {self.where}"))

    def spin(self):
        """Read the source and publish until shutdown; the source is closed at the end."""
        try:
            while not rospy.is_shutdown():
                samples = self.source.read(timeout=0.05)
                arrival, now = time.monotonic(), rospy.Time.now()
                if samples:
                    self._publish(self.stream.process(samples, arrival), arrival, now)
                if not self.source.connected:
                    self._set_status("connecting")
                elif self._last_accepted is None or arrival - self._last_accepted > self.cfg["max_age"]:
                    self._set_status("silent")
                else:
                    self._set_status("streaming")
        finally:
            self.source.close()

    def _publish(self, out, arrival, now):
        frame, surface = self.cfg["world_frame"], self.cfg["surface_name"]
        stale = 0
        for gp in out.points:
            stamp = now - rospy.Duration.from_sec(gp.age)
            raw = PointStamped()
            raw.header.stamp, raw.header.frame_id = stamp, surface
            raw.point.x, raw.point.y, raw.point.z = gp.sample.x, gp.sample.y, gp.sample.confidence
            self.raw_pub.publish(raw)
            if gp.accepted:
                msg = PointStamped()
                msg.header.stamp, msg.header.frame_id = stamp, frame
                msg.point.x, msg.point.y, msg.point.z = (float(v) for v in gp.point)
                self.point_pub.publish(msg)
                self._last_accepted = arrival
            elif gp.reason == "stale":
                stale += 1
        if stale:
            rospy.logwarn_throttle(5.0, f"{NODE}: {stale} gaze sample(s) older than ~max_age "
                                        f"({self.cfg['max_age']:g} s) dropped")
        for blink in out.blinks:
            self.blink_pub.publish(Header(stamp=now - rospy.Duration.from_sec(max(0.0, arrival - blink.start)),
                                          frame_id=surface))


def main():
    """Entry point of scripts/gaze_node."""
    rospy.init_node(NODE)
    try:
        node = GazeNode()
    except (ValueError, RuntimeError) as err:
        rospy.logfatal(f"{NODE}: {err}")
        raise SystemExit(1)
    node.spin()


__all__ = ["GazeNode", "PARAMS", "main"]
