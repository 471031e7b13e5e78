"""sensor_msgs/CameraInfo -> :class:`~fastorient.control.intrinsics.Intrinsics`, for the nodes.

Every node that needs the wrist camera's intrinsics (grasp_supervisor, servo_node,
auto_wrist_node, gaze_teleop_node) reads its ``camera_info`` through
:func:`intrinsics_from_camera_info`: a message that
:meth:`Intrinsics.from_k <fastorient.control.intrinsics.Intrinsics.from_k>` refuses (K not 3x3,
not finite, zero focal lengths -- camera_info_manager's "not calibrated" -- or a non-positive
image size) is ignored with one error line every :data:`LOG_PERIOD` s saying why, since the node
cannot work without a calibration. The message is read by duck typing (``K``, ``width``,
``height``), so this is unit-tested without a ROS master.
"""
from typing import Optional

import rospy

from fastorient.control.intrinsics import Intrinsics

#: [s] at most one log line per this period about ignored camera_info messages.
LOG_PERIOD = 5.0


def intrinsics_from_camera_info(msg, node: str) -> Optional[Intrinsics]:
    """The intrinsics of a CameraInfo message, or None (logged, throttled) when it has none.

    Args:
        msg: a sensor_msgs/CameraInfo (or anything with K, width and height).
        node: the node's name, the prefix of the log line.

    Returns:
        The Intrinsics, or None when the message cannot be used; it never raises for a bad
        message.
    """
    try:
        return Intrinsics.from_k(msg.K, msg.width, msg.height)
    except (ValueError, TypeError) as err:
        # rospy throttles per call site: this line, for whichever node calls it in the process.
        rospy.logerr_throttle(LOG_PERIOD, f"{node}: camera_info ignored: {err}")
        return None


__all__ = ["LOG_PERIOD", "intrinsics_from_camera_info"]
