"""Keys -> a virtual gamepad (Joy axes and buttons), for keyboard_teleop (no ROS, no terminal I/O).

keyboard_teleop publishes this pad on ``joy`` and teleop_node maps it with
config/pads/keyboard.yaml, exactly as it maps a gamepad: one path, one set of safety rules
(deadman, staleness, layout check, grasp only with an object in view). The bindings move the
camera as the user sees the wrist-camera image::

    w / s  (up / down arrows)      up / down in the image         (camera -y / +y)
    a / d  (left / right arrows)   left / right in the image      (camera -x / +x)
    r / f                          forward to / back from the object (camera +z / -z)
    z / x                          turn the wrist ccw / cw (automatic wrist off)
    space                          stop now
    + / -                          speed x1.25 / x0.8
    t                              automatic wrist control on / off
    g                              grasp the object in view
    c                              cancel the running grasp
    q, ESC, Ctrl-C                 quit

A terminal repeats a held key (after its repeat delay, then ~30 Hz), so a motion or wrist key
acts for ``hold_time`` after its last repeat and then stops by itself: a released key, a closed
terminal or a lost connection never leaves motion running. (Until the terminal's first repeat,
typically 0.25-0.5 s, a held key may pause once.) Upper-case keys act like lower-case ones.

The pad (:data:`PAD`; config/pads/keyboard.yaml must match it, test_teleop_pads checks): axes
follow the joy driver's signs so teleop_node's common ``scale_linear`` applies -- axis 0 = left
(+) / right (-), 1 = up (+) / down (-), 2 = forward (+) / back (-), each at ``speed`` (a
fraction of full deflection); buttons 0 deadman (held while a motion or wrist key acts),
1 grasp, 2 cancel, 3 auto-wrist toggle (one message each press), 4 wrist ccw, 5 wrist cw.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

#: The virtual pad's layout: axis and button indices, and its size.
PAD = {
    "axis_linear": {"x": 0, "y": 1, "z": 2},
    "enable_button": 0, "enable_turbo_button": -1, "grasp_button": 1, "cancel_button": 2,
    "auto_wrist_button": 3, "wrist_ccw_button": 4, "wrist_cw_button": 5,
    "axes_count": 3, "buttons_count": 6,
}
DEADMAN, GRASP, CANCEL, TOGGLE, WRIST_CCW, WRIST_CW = 0, 1, 2, 3, 4, 5

#: Key -> unit direction in the camera frame (x right, y down, z forward).
MOTION_KEYS: Dict[str, Tuple[float, float, float]] = {
    "w": (0.0, -1.0, 0.0), "s": (0.0, 1.0, 0.0),
    "a": (-1.0, 0.0, 0.0), "d": (1.0, 0.0, 0.0),
    "r": (0.0, 0.0, 1.0), "f": (0.0, 0.0, -1.0),
    "up": (0.0, -1.0, 0.0), "down": (0.0, 1.0, 0.0),
    "left": (-1.0, 0.0, 0.0), "right": (1.0, 0.0, 0.0),
}
#: Key -> wrist button held.
WRIST_KEYS = {"z": WRIST_CCW, "x": WRIST_CW}
#: Key -> button sent once (an edge for teleop_node).
PULSE_KEYS = {"g": GRASP, "c": CANCEL, "t": TOGGLE}
STOP_KEYS = (" ",)
QUIT_KEYS = ("q", "\x1b", "\x03")   # q, ESC, Ctrl-C (a byte in raw mode)
FASTER_KEYS, SLOWER_KEYS = ("+", "="), ("-", "_")

#: The key map, as printed by keyboard_teleop.
HELP = __doc__.split("::", 1)[1].strip("\n").split("\n\n")[0]

_NAMES = {GRASP: "grasp", CANCEL: "cancel", TOGGLE: "auto wrist toggle"}


def camera_to_axes(direction: Tuple[float, float, float], speed: float) -> List[float]:
    """A camera-frame unit direction -> the pad's three axes (joy signs: + = left, up, forward)."""
    x, y, z = direction
    return [-x * speed + 0.0, -y * speed + 0.0, z * speed + 0.0]


@dataclass
class KeyboardConfig:
    """Speeds and timing.

    Attributes:
        speed: initial speed, a fraction of the full stick deflection in (0, 1] (teleop_node's
            ``scale_linear`` turns it into m/s: 0.6 x 0.05 = 0.03 m/s).
        min_speed, max_speed: the range ``+``/``-`` may set, within (0, 1].
        hold_time: seconds a motion or wrist key keeps acting after its last (repeated) press.
    """

    speed: float = 0.6
    min_speed: float = 0.2
    max_speed: float = 1.0
    hold_time: float = 0.3

    def __post_init__(self):
        if not 0 < self.min_speed <= self.speed <= self.max_speed <= 1.0:
            raise ValueError(f"need 0 < min_speed <= speed <= max_speed <= 1, got {self.min_speed}, "
                             f"{self.speed}, {self.max_speed}")
        if not self.hold_time > 0:
            raise ValueError(f"hold_time must be > 0 s, got {self.hold_time!r}")


class KeyboardTeleop:
    """Key presses in, the virtual pad's state out.

    Attributes:
        speed: the current speed (fraction of full deflection).
        quit_requested: a quit key was pressed.
        last_action: what the last key did, for the status line.
    """

    def __init__(self, config: Optional[KeyboardConfig] = None):
        self.config = config or KeyboardConfig()
        self.speed = self.config.speed
        self.quit_requested = False
        self.last_action = ""
        self._direction: Tuple[float, float, float] = (0.0, 0.0, 0.0)
        self._t_motion: Optional[float] = None
        self._wrist: Optional[int] = None
        self._t_wrist: Optional[float] = None
        self._pulses: set = set()

    def _stop(self) -> None:
        self._t_motion = self._t_wrist = None
        self._wrist = None

    def press(self, key: str, t: float) -> None:
        """One key press (or terminal repeat) at time ``t`` (s). Unknown keys change nothing."""
        k = key.lower() if len(key) == 1 else key
        if k in MOTION_KEYS:
            self._direction, self._t_motion = MOTION_KEYS[k], t
            self.last_action = f"move {k}"
        elif k in WRIST_KEYS:
            self._wrist, self._t_wrist = WRIST_KEYS[k], t
            self.last_action = "wrist " + ("ccw" if WRIST_KEYS[k] == WRIST_CCW else "cw")
        elif k in STOP_KEYS:
            self._stop()
            self.last_action = "stop"
        elif k in PULSE_KEYS:
            if PULSE_KEYS[k] == GRASP:
                self._stop()          # grasping: the user's motion stops
            self._pulses.add(PULSE_KEYS[k])
            self.last_action = _NAMES[PULSE_KEYS[k]]
        elif k in QUIT_KEYS:
            self._stop()
            self.quit_requested = True
            self.last_action = "quit"
        elif k in FASTER_KEYS:
            self.speed = min(self.config.max_speed, self.speed * 1.25)
            self.last_action = "faster"
        elif k in SLOWER_KEYS:
            self.speed = max(self.config.min_speed, self.speed * 0.8)
            self.last_action = "slower"

    def _held(self, t_key: Optional[float], t: float) -> bool:
        return t_key is not None and 0.0 <= t - t_key <= self.config.hold_time

    def pad(self, t: float) -> Tuple[List[float], List[int]]:
        """The pad at time ``t``: ``(axes, buttons)`` for one Joy message.

        A pressed grasp, cancel or toggle key shows in the next call only (then 0 again: one
        press, one rising edge).
        """
        axes = [0.0] * PAD["axes_count"]
        buttons = [0] * PAD["buttons_count"]
        moving = self._held(self._t_motion, t)
        turning = self._held(self._t_wrist, t)
        if moving:
            axes = camera_to_axes(self._direction, self.speed)
        if turning:
            buttons[self._wrist] = 1
        if moving or turning:
            buttons[DEADMAN] = 1
        for b in self._pulses:
            buttons[b] = 1
        self._pulses.clear()
        return axes, buttons

    @staticmethod
    def released() -> Tuple[List[float], List[int]]:
        """All axes centred, all buttons up (sent on exit: every deadman reads released)."""
        return [0.0] * PAD["axes_count"], [0] * PAD["buttons_count"]
