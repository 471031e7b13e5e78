"""keyboard_teleop: drive the wrist camera from a terminal, as a virtual gamepad on ``joy``.

    rosrun fastorient keyboard_teleop joy:=/teleop/joy

It reads keys in raw mode (the key map is printed; :mod:`fastorient.teleop.keyboard`) and
publishes the keyboard pad as sensor_msgs/Joy on ``joy``, on every key and at ``~rate`` Hz;
teleop_node, loaded with config/pads/keyboard.yaml (``teleop_joy.launch joy_config:=keyboard``),
turns it into camera twists, grasps and the automatic-wrist toggle exactly as it does a gamepad.
A motion key acts only while the terminal repeats it (``~hold_time`` after the last repeat the
axes return to zero); on exit -- q, ESC, Ctrl-C, SIGTERM, SIGINT, SIGHUP, an error -- one
released (all-zero) Joy is published and the terminal is restored as it was. Without a terminal
on stdin it exits at once with an error (status 2).

Topics: ``joy`` (sensor_msgs/Joy, out); ``auto_wrist/enable`` (std_msgs/Bool, in, optional:
shown on the status line).

Private parameters: ``~rate`` (Hz, 20), ``~speed``, ``~min_speed``, ``~max_speed`` (fractions
of full deflection; defaults :class:`~fastorient.teleop.keyboard.KeyboardConfig`'s),
``~hold_time`` (s, 0.3), ``~frame_id`` (the Joy's, "keyboard").
"""
import os
import sys
import time

import rospy
from sensor_msgs.msg import Joy
from std_msgs.msg import Bool

from fastorient.ros.node_params import Param, positive, read_params
from fastorient.teleop.keyboard import KeyboardConfig, KeyboardTeleop
from fastorient.teleop.terminal import NotATerminal, run_keyboard

NODE = "keyboard_teleop"
_K = KeyboardConfig()

#: Private parameters (the keyboard's defaults are KeyboardConfig's).
PARAMS = {
    "rate": Param(20.0, float, positive, "[Hz] Joy messages while running (teleop_node's "
                  "~timeout must be longer than 1/rate)"),
    "speed": Param(_K.speed, float, positive, "initial speed, fraction of full deflection"),
    "min_speed": Param(_K.min_speed, float, positive, "lowest speed - may set"),
    "max_speed": Param(_K.max_speed, float, positive, "highest speed + may set (<= 1)"),
    "hold_time": Param(_K.hold_time, float, positive, "[s] a key acts this long after its last repeat"),
    "frame_id": Param("keyboard", str, doc="header.frame_id of the Joy messages"),
}

NO_TTY = (f"{NODE}: stdin is not a terminal -- it reads single keys in raw mode. Run it in a "
          "terminal: rosrun fastorient keyboard_teleop joy:=/teleop/joy (from roslaunch, give the "
          "node launch-prefix=\"xterm -e\"; teleop_joy.launch has keyboard_terminal:=...)")


def main():
    if not os.isatty(sys.stdin.fileno()):
        sys.stderr.write(NO_TTY + "\n")
        raise SystemExit(2)
    # Our own signal handling: SIGINT/SIGTERM end the loop, which then releases the pad and
    # restores the terminal before rospy shuts down (rospy's handlers would close the publisher
    # first).
    rospy.init_node(NODE, disable_signals=True)
    try:
        cfg = read_params(PARAMS, rospy.get_param, NODE, rospy.loginfo)
        keys = KeyboardTeleop(KeyboardConfig(speed=cfg["speed"], min_speed=cfg["min_speed"],
                                             max_speed=cfg["max_speed"], hold_time=cfg["hold_time"]))
    except ValueError as err:
        rospy.logfatal("%s: %s", NODE, err)
        rospy.signal_shutdown("bad parameter")
        raise SystemExit(1) from err
    pub = rospy.Publisher("joy", Joy, queue_size=10)
    auto_wrist = {"on": None}
    rospy.Subscriber("auto_wrist/enable", Bool, lambda m: auto_wrist.update(on=m.data), queue_size=1)

    def publish(axes, buttons):
        msg = Joy(axes=axes, buttons=buttons)
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = cfg["frame_id"]
        pub.publish(msg)

    def status():
        on = auto_wrist["on"]
        return "auto wrist " + ("?" if on is None else "ON" if on else "OFF")

    rospy.loginfo("%s: publishing the keyboard pad on %s", NODE, rospy.resolve_name("joy"))
    try:
        reason = run_keyboard(sys.stdin.fileno(), lambda text: (sys.stdout.write(text), sys.stdout.flush()),
                              publish, keys, rate=cfg["rate"], status=status,
                              should_stop=rospy.is_shutdown)
    except NotATerminal:
        sys.stderr.write(NO_TTY + "\n")
        raise SystemExit(2) from None
    finally:
        time.sleep(0.2)      # let the released Joy reach the subscribers
        rospy.signal_shutdown("keyboard_teleop quit")
    rospy.loginfo("%s: stopped (%s)", NODE, reason)
