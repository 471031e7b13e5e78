"""Joystick axes and buttons -> a camera motion command and grasp/cancel/wrist requests (no ROS).

The user steers *where* the camera goes (three translations in the camera frame: x right,
y down, z forward along the optical axis) and *when* to grasp. The wrist is automatic
(auto_wrist_node turns it to the object in view; the grasp supervisor during a grasp); one
button toggles that automatic wrist control, and with it off two held buttons turn the wrist
about the optical axis (``wrist_rate``; teleop_node forwards it only then).

The semantics follow ``teleop_twist_joy``:

- ``axis_linear`` maps each camera-frame translation (``"x"``, ``"y"``, ``"z"``) to a joystick
  axis index; ``scale_linear`` gives its speed at full deflection (m/s, sign included, so an
  axis can be inverted) and ``scale_linear_turbo`` the speed while the turbo button is held;
- nothing moves unless the deadman (``enable_button``) is held, or ``require_enable_button``
  is false; releasing it gives zero motion at once;
- an axis index or button index the message does not have reads as 0 (never as motion).

The layout check: ``axes_count`` / ``buttons_count`` (the pad's, from config/pads/*.yaml) must
equal the message's lengths, else the message is rejected like a malformed one -- a pad of
another layout (or a truncated message) never moves the arm. 0 = that length is not checked.

Safety rules added on top:

- a deadzone around the stick's centre, rescaled so the output is continuous at its edge
  (the ``joy`` driver's "smooth" deadzone);
- staleness: when no input arrived for more than ``timeout`` seconds the motion is zero, so a
  silent or unplugged joystick never leaves the arm moving (``joy_node`` must autorepeat faster
  than ``1 / timeout`` for a held stick to keep moving);
- a message with NaN/inf axes or buttons other than 0/1 is malformed: it yields zero motion and
  no button edges;
- the speed is capped at ``max_speed`` (m/s, the norm of the three translations);
- ``grasp``, ``cancel`` and ``toggle_auto_wrist`` are *rising edges* of their buttons (pressed
  in this message, released in the previous one). The first message after start-up, after a
  stale gap or after a rejected message only sets the reference: a button already held then is
  not a press;
- ``wrist_rate`` (rad/s about the optical axis, + = REP 103's positive rotation about camera z:
  the scene turns counter-clockwise in the wrist-camera image) is ``+scale_wrist`` while
  ``wrist_ccw_button`` is held, ``-scale_wrist`` for ``wrist_cw_button``, 0 for both or neither,
  and 0 unless the deadman is held.

Example::

    mapper = JoystickMapper(JoystickConfig())
    cmd = mapper.update(axes, buttons, t=now)     # on every Joy message
    cmd = mapper.command(t=now)                   # on a timer: zero once stale
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Optional, Sequence, Tuple

AXES = ("x", "y", "z")
ZERO = (0.0, 0.0, 0.0)
#: The button fields of :class:`JoystickConfig`: each a button index or -1, all different.
BUTTON_FIELDS = ("enable_button", "enable_turbo_button", "grasp_button", "cancel_button",
                 "auto_wrist_button", "wrist_ccw_button", "wrist_cw_button")
#: Its layout fields: what a pad file (config/pads/*.yaml) sets; the rest is common.
LAYOUT_FIELDS = ("axis_linear",) + BUTTON_FIELDS + ("axes_count", "buttons_count")


def apply_deadzone(value: float, deadzone: float) -> float:
    """The ``joy`` driver's smooth deadzone: 0 inside it, rescaled to reach +-1 outside.

    Args:
        value: an axis value in [-1, 1] (larger magnitudes are clipped).
        deadzone: the half-width of the dead band, in [0, 1).

    Returns:
        0 for ``|value| <= deadzone``, else ``sign(value) * (|value| - deadzone) / (1 - deadzone)``.
    """
    if not 0.0 <= deadzone < 1.0:
        raise ValueError(f"deadzone must be in [0, 1), got {deadzone!r}")
    v = max(-1.0, min(1.0, float(value)))
    if abs(v) <= deadzone:
        return 0.0
    return math.copysign((abs(v) - deadzone) / (1.0 - deadzone), v)


@dataclass
class JoystickConfig:
    """How the joystick maps to motion (defaults: the mapping of config/teleop_joy.yaml).

    Attributes:
        axis_linear: camera axis name ("x" right, "y" down, "z" forward) -> joystick axis index.
        scale_linear: camera axis name -> speed at full deflection (m/s); sign inverts.
        scale_linear_turbo: the same while the turbo button is held.
        enable_button: the deadman button index.
        enable_turbo_button: the turbo deadman index, -1 = none.
        require_enable_button: when false, motion needs no deadman (not recommended).
        grasp_button: the button whose press requests an automatic grasp, -1 = none.
        cancel_button: the button whose press cancels a running grasp, -1 = none.
        auto_wrist_button: the button whose press toggles automatic wrist control, -1 = none.
        wrist_ccw_button: held (with the deadman): turn the wrist at +scale_wrist, -1 = none.
        wrist_cw_button: held (with the deadman): turn the wrist at -scale_wrist, -1 = none.
        scale_wrist: the wrist's turning speed on those buttons (rad/s, > 0).
        axes_count: the pad's number of axes; other lengths are rejected (0 = not checked).
        buttons_count: the pad's number of buttons; other lengths are rejected (0 = not checked).
        deadzone: the stick dead band in [0, 1).
        timeout: seconds without input after which motion is zero (> 0).
        max_speed: cap on the translation speed (m/s, > 0).
    """

    # The Xbox 360 pad through the joy driver (config/pads/xbox.yaml; test_teleop_pads checks
    # that they agree): left stick = image plane, right stick vertical = forward/back.
    # ROS joy axes are + for left and up, the camera's x is right and y down.
    axis_linear: Mapping[str, int] = field(default_factory=lambda: {"x": 0, "y": 1, "z": 4})
    scale_linear: Mapping[str, float] = field(default_factory=lambda: {"x": -0.05, "y": -0.05, "z": 0.05})
    scale_linear_turbo: Mapping[str, float] = field(default_factory=lambda: {"x": -0.1, "y": -0.1, "z": 0.1})
    enable_button: int = 4
    enable_turbo_button: int = 5
    require_enable_button: bool = True
    grasp_button: int = 0
    cancel_button: int = 1
    auto_wrist_button: int = 6
    wrist_ccw_button: int = 2
    wrist_cw_button: int = 3
    scale_wrist: float = 0.5
    axes_count: int = 8
    buttons_count: int = 11
    deadzone: float = 0.05
    # joy_node autorepeats at 20 Hz (0.05 s): 0.12 s rides out one late message, and with
    # teleop_node's 50 Hz check a silent pad is stopped within 0.12 + 0.02 s.
    timeout: float = 0.12
    max_speed: float = 0.15

    def __post_init__(self):
        for name in ("axis_linear", "scale_linear", "scale_linear_turbo"):
            mapping = dict(getattr(self, name))
            unknown = set(mapping) - set(AXES)
            if unknown:
                raise ValueError(f"{name}: unknown camera axes {sorted(unknown)}; use x, y, z "
                                 "(camera frame: x right, y down, z forward)")
            setattr(self, name, mapping)
        for axis, index in self.axis_linear.items():
            if int(index) != index or index < 0:
                raise ValueError(f"axis_linear.{axis} = {index!r}: expected an axis index >= 0")
        for name in ("scale_linear", "scale_linear_turbo"):
            for axis, scale in getattr(self, name).items():
                if not math.isfinite(float(scale)):
                    raise ValueError(f"{name}.{axis} = {scale!r}: expected a finite speed")
        for name in BUTTON_FIELDS:
            if int(getattr(self, name)) != getattr(self, name) or getattr(self, name) < -1:
                raise ValueError(f"{name} = {getattr(self, name)!r}: expected a button index or -1")
        if self.require_enable_button and self.enable_button < 0 and self.enable_turbo_button < 0:
            raise ValueError("require_enable_button is true but no enable (deadman) button is set")
        used = {name: getattr(self, name) for name in BUTTON_FIELDS if getattr(self, name) >= 0}
        if len(used) != len(set(used.values())):
            raise ValueError(f"the buttons must differ: {used}")
        for name in ("axes_count", "buttons_count"):
            if int(getattr(self, name)) != getattr(self, name) or getattr(self, name) < 0:
                raise ValueError(f"{name} = {getattr(self, name)!r}: expected a count >= 0 (0 = not checked)")
        if self.axes_count:
            outside = {a: i for a, i in self.axis_linear.items() if i >= self.axes_count}
            if outside:
                raise ValueError(f"axis_linear {outside}: the pad has only {self.axes_count} axes (axes_count)")
        if self.buttons_count:
            outside = {n: b for n, b in used.items() if b >= self.buttons_count}
            if outside:
                raise ValueError(f"{outside}: the pad has only {self.buttons_count} buttons (buttons_count)")
        if not (math.isfinite(self.scale_wrist) and self.scale_wrist > 0.0):
            raise ValueError(f"scale_wrist must be a finite speed > 0 rad/s, got {self.scale_wrist!r}")
        if not 0.0 <= self.deadzone < 1.0:
            raise ValueError(f"deadzone must be in [0, 1), got {self.deadzone!r}")
        if not self.timeout > 0.0:
            raise ValueError(f"timeout must be > 0 s, got {self.timeout!r}")
        if not self.max_speed > 0.0:
            raise ValueError(f"max_speed must be > 0 m/s, got {self.max_speed!r}")


@dataclass(frozen=True)
class JoyCommand:
    """What the joystick asks for at one instant.

    Attributes:
        linear: camera-frame translation velocity (vx right, vy down, vz forward), m/s.
        enabled: the deadman (or turbo deadman) is held and the input is fresh and well-formed.
        grasp: the grasp button was just pressed (rising edge, this message only).
        cancel: the cancel button was just pressed (rising edge, this message only).
        toggle_auto_wrist: the auto-wrist button was just pressed (rising edge, this message only).
        wrist_rate: rad/s about the optical axis asked by the held wrist buttons (0 without the
            deadman); used only while automatic wrist control is off.
        stale: no input for more than the timeout (or none yet).
        problem: why the last message was ignored (malformed, wrong layout), else "".
    """

    linear: Tuple[float, float, float] = ZERO
    enabled: bool = False
    grasp: bool = False
    cancel: bool = False
    toggle_auto_wrist: bool = False
    wrist_rate: float = 0.0
    stale: bool = True
    problem: str = ""

    @property
    def moving(self) -> bool:
        """Any non-zero translation or wrist rate."""
        return any(v != 0.0 for v in self.linear) or self.wrist_rate != 0.0


def cap_speed(linear: Sequence[float], max_speed: float) -> Tuple[float, float, float]:
    """Scale ``linear`` down (direction kept) so its norm is at most ``max_speed``."""
    norm = math.sqrt(sum(v * v for v in linear))
    if norm <= max_speed or norm == 0.0:
        return tuple(float(v) for v in linear)
    k = max_speed / norm
    return tuple(float(v) * k for v in linear)


class JoystickMapper:
    """Stateful mapping of Joy messages to :class:`JoyCommand` (edges and staleness need state).

    Args:
        config: the mapping; validated on construction.
    """

    def __init__(self, config: Optional[JoystickConfig] = None):
        self.config = config or JoystickConfig()
        self._last_t: Optional[float] = None
        self._prev_buttons: Optional[Tuple[int, ...]] = None
        self._last: JoyCommand = JoyCommand()

    @staticmethod
    def _button(buttons: Sequence[int], index: int) -> bool:
        return 0 <= index < len(buttons) and bool(buttons[index])

    def _edge(self, buttons: Sequence[int], index: int) -> bool:
        if self._prev_buttons is None or index < 0:
            return False
        return self._button(buttons, index) and not self._button(self._prev_buttons, index)

    def reset(self) -> None:
        """Forget the input history (next message only sets the button reference)."""
        self._last_t = None
        self._prev_buttons = None
        self._last = JoyCommand()

    def update(self, axes: Sequence[float], buttons: Sequence[int], t: float) -> JoyCommand:
        """Take one Joy message received at time ``t`` (s, monotonic) and return the command.

        Args:
            axes: the message's axes (floats in [-1, 1]; larger values are clipped).
            buttons: the message's buttons (0/1; any other value makes the message malformed).
            t: its arrival time, on the clock later passed to :meth:`command`.
        """
        cfg = self.config
        if self._last_t is not None and t - self._last_t > cfg.timeout:
            # A gap longer than the timeout: what happened to the buttons in between is unknown.
            self._prev_buttons = None
        try:
            values = [float(a) for a in axes]
            pressed = tuple(int(b) for b in buttons)
        except (TypeError, ValueError) as err:
            values, pressed = None, None
            problem = f"axes/buttons are not numbers: {err}"
        else:
            bad = [i for i, v in enumerate(values) if not math.isfinite(v)]
            not_binary = [i for i, b in enumerate(pressed) if b not in (0, 1)]
            problem = (f"non-finite axes at indices {bad}" if bad else
                       f"buttons other than 0/1 at indices {not_binary}" if not_binary else
                       self.layout_problem(values, pressed))
        if problem:
            # Malformed: no motion, no edges, and the next good message only sets the reference.
            self._last_t = t
            self._prev_buttons = None
            self._last = JoyCommand(stale=False, problem=problem)
            return self._last

        grasp = self._edge(pressed, cfg.grasp_button)
        cancel = self._edge(pressed, cfg.cancel_button)
        toggle = self._edge(pressed, cfg.auto_wrist_button)
        turbo = self._button(pressed, cfg.enable_turbo_button)
        enabled = (not cfg.require_enable_button) or turbo or self._button(pressed, cfg.enable_button)
        linear, wrist = ZERO, 0.0
        if enabled:
            turn = (int(self._button(pressed, cfg.wrist_ccw_button))
                    - int(self._button(pressed, cfg.wrist_cw_button)))
            wrist = cfg.scale_wrist * turn + 0.0
            scales = cfg.scale_linear_turbo if turbo else cfg.scale_linear
            out = []
            for axis in AXES:
                index = cfg.axis_linear.get(axis)
                if index is None or index >= len(values):
                    out.append(0.0)
                    continue
                out.append(float(scales.get(axis, 0.0)) * apply_deadzone(values[index], cfg.deadzone))
            linear = cap_speed(out, cfg.max_speed)
        self._last_t = t
        self._prev_buttons = pressed
        self._last = JoyCommand(linear=tuple(v + 0.0 for v in linear), enabled=enabled,
                                grasp=grasp, cancel=cancel, toggle_auto_wrist=toggle,
                                wrist_rate=wrist, stale=False)
        return self._last

    def layout_problem(self, axes: Sequence, buttons: Sequence) -> str:
        """Why a message of these lengths does not fit the configured layout, else ""."""
        cfg = self.config
        wrong = []
        if cfg.axes_count and len(axes) != cfg.axes_count:
            wrong.append(f"{len(axes)} axes (the pad has {cfg.axes_count})")
        if cfg.buttons_count and len(buttons) != cfg.buttons_count:
            wrong.append(f"{len(buttons)} buttons (the pad has {cfg.buttons_count})")
        if not wrong:
            return ""
        return ("wrong layout: " + " and ".join(wrong) +
                "; another pad? choose its joy_config, or set axes_count/buttons_count")

    def command(self, t: float) -> JoyCommand:
        """The held command at time ``t``: the last one while fresh (without its edges), else zero.

        Edges are reported once, by :meth:`update`; this repeats only the motion.
        """
        if self._last_t is None or t - self._last_t > self.config.timeout:
            return JoyCommand(stale=True)
        last = self._last
        return JoyCommand(linear=last.linear, enabled=last.enabled, wrist_rate=last.wrist_rate,
                          stale=False, problem=last.problem)
