"""Subscribe to an image over image_transport's ``raw`` or ``compressed`` transport, in rospy.

image_transport resolves the base topic first (remappings included) and appends the transport:
with ``~image_transport: compressed`` a node that reads ``image_raw`` remapped to
``/camera/image_raw`` subscribes ``/camera/image_raw/compressed`` (sensor_msgs/CompressedImage).
:func:`subscribe` does the same; the decoding is :mod:`fastorient.ros.compressed_image`'s.
"""
import rospy
from sensor_msgs.msg import CompressedImage, Image

from fastorient.ros.compressed_image import TRANSPORTS


def topic_for(base, transport):
    """The resolved topic and message class of ``base`` over ``transport``."""
    if transport not in TRANSPORTS:
        raise ValueError(f"~image_transport must be one of {', '.join(TRANSPORTS)}, got {transport!r}")
    resolved = rospy.resolve_name(base)
    if transport == "compressed":
        return resolved + "/compressed", CompressedImage
    return resolved, Image


def subscribe(base, transport, callback, **kwargs):
    """A rospy.Subscriber of ``base`` over ``transport`` (keyword arguments passed on).

    Decode what arrives with ``decoder_for(transport)(msg, max_pixels)`` (take it before
    subscribing: callbacks may start at once).
    """
    topic, cls = topic_for(base, transport)
    return rospy.Subscriber(topic, cls, callback, **kwargs)
