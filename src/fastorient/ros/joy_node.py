"""joy_node: a gamepad (Linux evdev) -> sensor_msgs/Joy, like the ``joy`` package's node.

Debian's ROS 1 has no ``joy`` driver; this node reads the pad with the ``evdev`` PyPI package
(:mod:`fastorient.teleop.gamepad`) and publishes ``joy`` (sensor_msgs/Joy) with joy's axis and
button order and signs, so teleop_twist_joy-style configurations apply.

Private parameters (the joy driver's names; ``retry_period`` is this node's own):

- ``~dev`` (str, ""): ``/dev/input/eventN``, ``/dev/input/jsN`` (resolved to its event node),
  a substring of the device name, or "" for the first gamepad found. ``~device`` is accepted as
  an alias (this node's older name); when both are set ``~dev`` wins, and the log says which
  was used;
- ``~deadzone`` (float, 0.05): joy's smooth deadzone, in [0, 1);
- ``~autorepeat_rate`` (Hz, 20.0): republish the current state this often without events; 0 =
  only on change (joy's default). teleop_node treats a Joy stream silent for its ``~timeout`` as
  stale, so a held stick needs autorepeat faster than ``1 / timeout``;
- ``~coalesce_interval`` (s, 0.001): axis events this close together go out in one message;
  button events are published at once;
- ``~retry_period`` (s, 1.0): how often a missing or lost device is looked for again.

Any other private parameter is reported at start-up (a warning naming it: a typo, or one of
joy's options this node does not have, such as ``~sticky_buttons``) and otherwise ignored.

A device that is absent at start or unplugged later is logged with the reason (missing,
permission, not a joystick, evdev not installed), one all-zero Joy is published so that every
deadman reads released at once, and the node keeps running and retries.
"""
import time

import rospy
from sensor_msgs.msg import Joy

from fastorient.ros.node_params import Param, non_negative, positive, read_params
from fastorient.teleop.gamepad import GamepadReader
from fastorient.teleop.joystick import apply_deadzone


def _unit_interval(value):
    if not 0.0 <= value < 1.0:
        raise ValueError("must be in [0, 1)")


#: Private parameters (the joy driver's names, but retry_period).
PARAMS = {
    "dev": Param(None, str, doc="/dev/input/eventN, /dev/input/jsN, a device-name substring; '' = first gamepad"),
    "device": Param(None, str, doc="alias of ~dev (this node's older name); ~dev wins"),
    "deadzone": Param(0.05, float, _unit_interval, "axis values within this of 0 read 0"),
    "autorepeat_rate": Param(20.0, float, non_negative, "[Hz] republish the last state; 0 = only on change"),
    "coalesce_interval": Param(0.001, float, non_negative, "[s] events this close together make one Joy"),
    "retry_period": Param(1.0, float, positive, "[s] between attempts to open a missing device"),
}


#: joy's parameters that this node does not implement (named in the warning as such).
JOY_UNSUPPORTED = ("dev_ff", "dev_name", "default_trig_val", "sticky_buttons")


def unknown_params(names, namespace):
    """The private parameters under ``namespace`` (the node's, ending in "/") that are not PARAMS.

    Args:
        names: every parameter name on the server (``rospy.get_param_names()``).
        namespace: the node's private namespace, e.g. ``/teleop/joy_node/``.

    Returns:
        Sorted ``(name, why)`` pairs, ``name`` relative to the namespace.
    """
    out = []
    for full in names:
        if not full.startswith(namespace):
            continue
        name = full[len(namespace):]
        top = name.split("/", 1)[0]
        if top in PARAMS:
            continue
        why = ("a joy driver parameter this joy_node does not implement" if top in JOY_UNSUPPORTED
               else f"not a joy_node parameter (known: {', '.join(PARAMS)})")
        out.append((name, why))
    return sorted(out)


def choose_device(dev, device):
    """The device spec from ``~dev`` and its alias ``~device`` (None = not set): (spec, which)."""
    if dev is not None and device is not None and dev != device:
        return dev, f"~dev={dev!r} (wins over ~device={device!r})"
    if dev is not None:
        return dev, f"~dev={dev!r}"
    if device is not None:
        return device, f"~device={device!r} (alias of joy's ~dev)"
    return "", "default (first gamepad)"


class JoyNode:
    """Reads the private parameters, then :meth:`run` publishes until shutdown.

    Args:
        reader: a :class:`GamepadReader` (tests pass one with a fake device); default: evdev
            on ``~dev``.

    Raises:
        ValueError: a parameter is out of range (the message names it).
    """

    def __init__(self, reader=None):
        for name, why in unknown_params(rospy.get_param_names(), rospy.get_name() + "/"):
            rospy.logwarn("joy_node: ignoring ~%s: %s", name, why)
        cfg = read_params(PARAMS, rospy.get_param)
        self.device, which = choose_device(cfg["dev"], cfg["device"])
        self.deadzone = cfg["deadzone"]
        self.autorepeat_rate, self.coalesce_interval = cfg["autorepeat_rate"], cfg["coalesce_interval"]
        self.retry_period = cfg["retry_period"]
        rospy.loginfo("joy_node: device %s deadzone=%.3f autorepeat_rate=%.1f Hz "
                      "coalesce_interval=%.3f s retry_period=%.1f s", which,
                      self.deadzone, self.autorepeat_rate, self.coalesce_interval, self.retry_period)
        self.reader = reader or GamepadReader(self.device)
        self.pub = rospy.Publisher("joy", Joy, queue_size=10)
        self.published = 0
        self._frame_id = self.device or "joy"

    def message(self, axes, buttons):
        """A stamped Joy message with the deadzone applied."""
        msg = Joy(axes=[apply_deadzone(a, self.deadzone) for a in axes], buttons=list(buttons))
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self._frame_id
        return msg

    def publish_state(self):
        state = self.reader.state
        self.pub.publish(self.message(state.axes, state.buttons))
        self.published += 1

    def publish_released(self):
        """One all-zero message of the last known size: every deadman reads released."""
        state = self.reader.state
        self.pub.publish(self.message([0.0] * len(state.axes), [0] * len(state.buttons)))

    def _connect(self):
        """Open the device, retrying every retry_period; False on shutdown."""
        last_reason = None
        while not rospy.is_shutdown():
            if self.reader.open():
                rospy.loginfo("joy_node: opened %r (%d axes, %d buttons)", self.reader.name,
                              len(self.reader.state.axes), len(self.reader.state.buttons))
                return True
            if self.reader.reason != last_reason:
                rospy.logerr("joy_node: no gamepad: %s; retrying every %.1f s",
                             self.reader.reason, self.retry_period)
                last_reason = self.reader.reason
            rospy.sleep(self.retry_period)
        return False

    def run(self):
        """Read and publish until shutdown."""
        period = 1.0 / self.autorepeat_rate if self.autorepeat_rate > 0 else None
        last_pub, pending_since = time.monotonic(), None
        while not rospy.is_shutdown():
            if not self.reader.connected:
                if not self._connect():
                    break
                self.publish_state()
                last_pub, pending_since = time.monotonic(), None
            now = time.monotonic()
            waits = [0.1]   # wake up at least this often to notice shutdown
            if pending_since is not None:
                waits.append(pending_since + self.coalesce_interval - now)
            if period is not None:
                waits.append(last_pub + period - now)
            changes = self.reader.poll(max(0.0, min(waits)))
            now = time.monotonic()
            if "lost" in changes:
                rospy.logerr("joy_node: %s; publishing released buttons, retrying every %.1f s",
                             self.reader.reason, self.retry_period)
                self.publish_released()
                continue
            if "button" in changes:
                pending_since = now - self.coalesce_interval   # buttons go out at once
            elif "axis" in changes and pending_since is None:
                pending_since = now
            due = pending_since is not None and now >= pending_since + self.coalesce_interval
            repeat = period is not None and now >= last_pub + period
            if due or repeat:
                self.publish_state()
                last_pub, pending_since = now, None
        self.reader.close()


def main():
    rospy.init_node("joy_node")
    try:
        node = JoyNode()
    except ValueError as err:
        rospy.logfatal("joy_node: %s", err)
        raise SystemExit(1) from err
    try:
        node.run()
    except rospy.ROSInterruptException:
        pass
