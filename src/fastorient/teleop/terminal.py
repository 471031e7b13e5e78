"""keyboard_teleop's terminal side: raw mode, key decoding, the publish loop (no ROS).

:func:`run_keyboard` is the whole program but the ROS publisher: it puts the terminal in raw
mode, prints the key map, feeds each key to :class:`~fastorient.teleop.keyboard.KeyboardTeleop`
and calls ``publish(axes, buttons)`` on every key and at ``rate`` Hz (so the receiver sees a
steady stream, as from joy_node's autorepeat, and goes stale when it stops). Whatever ends it --
a quit key (q, ESC, Ctrl-C: raw mode delivers Ctrl-C as a key), SIGTERM, SIGINT or SIGHUP,
the terminal closing, an exception -- it publishes the released pad (all zero) and puts the
terminal back exactly as it found it (``termios.tcgetattr`` before = after).
"""
from __future__ import annotations

import errno
import os
import select
import signal
import termios
import threading
import time
import tty
from typing import Callable, List, Optional

from fastorient.teleop.keyboard import HELP, KeyboardTeleop

#: Escape sequences of the arrow keys (normal and application cursor mode).
ARROWS = {"A": "up", "B": "down", "C": "right", "D": "left"}
#: The signals that end the program cleanly.
STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)


class NotATerminal(RuntimeError):
    """stdin is not a terminal: raw-mode key reading is impossible."""


def _final(data: str, start: int) -> int:
    """Index of the final byte of the escape sequence whose parameters start at ``start``, or -1."""
    for j in range(start, len(data)):
        if "\x40" <= data[j] <= "\x7e":
            return j
    return -1


def decode_keys(data: str) -> List[str]:
    """Characters read from a raw terminal -> key names.

    Single characters stay as they are; the arrow keys' escape sequences (``ESC [ A``, also
    with modifiers like ``ESC [ 1 ; 5 A``, and ``ESC O A``) become "up", "down", "right",
    "left"; other escape sequences (function keys, ...) and truncated ones are dropped; an ESC
    not followed by ``[`` or ``O`` is the ESC key.
    """
    keys, i, n = [], 0, len(data)
    while i < n:
        c = data[i]
        if c == "\x1b" and i + 1 < n and data[i + 1] in "[O":
            j = _final(data, i + 2)
            if j < 0:
                break                       # truncated: drop the rest
            params = data[i + 2:j]
            if data[j] in ARROWS and all(ch.isdigit() or ch == ";" for ch in params):
                keys.append(ARROWS[data[j]])
            i = j + 1
            continue
        keys.append(c)
        i += 1
    return keys


def _incomplete(data: bytes) -> bool:
    """``data`` ends inside an escape sequence (more bytes are on their way)."""
    k = data.rfind(b"\x1b")
    if k < 0:
        return False
    tail = data[k:]
    if len(tail) == 1:
        return True
    if tail[1:2] not in (b"[", b"O"):
        return False
    return not any(0x40 <= b <= 0x7E for b in tail[2:])


class KeyReader:
    """Keys from a raw terminal file descriptor.

    Args:
        fd: the terminal's descriptor.
        esc_wait: seconds to wait after a lone ESC for the rest of an escape sequence.
    """

    def __init__(self, fd: int, esc_wait: float = 0.03):
        self.fd = fd
        self.esc_wait = esc_wait

    def _read(self, timeout: float) -> Optional[bytes]:
        ready, _, _ = select.select([self.fd], [], [], max(0.0, timeout))
        if not ready:
            return None
        try:
            data = os.read(self.fd, 1024)
        except OSError as err:
            if err.errno == errno.EIO:      # the pty's other side is gone
                raise EOFError("the terminal closed") from err
            raise
        if not data:
            raise EOFError("the terminal closed")
        return data

    def read(self, timeout: float) -> List[str]:
        """The keys typed within ``timeout`` s (an empty list when none).

        Raises:
            EOFError: the terminal closed (hang-up).
        """
        data = self._read(timeout)
        if data is None:
            return []
        while _incomplete(data):
            more = self._read(self.esc_wait)
            if more is None:
                break
            data += more
        return decode_keys(data.decode("utf-8", errors="ignore"))


class RawTerminal:
    """Context manager: ``fd`` in raw mode inside, its exact previous attributes restored after.

    Raises:
        NotATerminal: ``fd`` is not a terminal.
    """

    def __init__(self, fd: int):
        if not os.isatty(fd):
            raise NotATerminal("stdin is not a terminal")
        self.fd = fd
        self.saved = termios.tcgetattr(fd)

    def __enter__(self):
        tty.setraw(self.fd, termios.TCSANOW)
        return self

    def __exit__(self, *exc):
        try:
            termios.tcsetattr(self.fd, termios.TCSANOW, self.saved)
        except termios.error as err:
            if err.args[0] != errno.EIO:    # EIO: the terminal hung up, nothing left to restore
                raise
        return False


class _Signals:
    """SIGTERM/SIGINT/SIGHUP set a flag (the loop then ends normally); old handlers restored."""

    def __init__(self):
        self.received: Optional[int] = None
        self._old = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in STOP_SIGNALS:
                self._old[sig] = signal.signal(sig, self._on_signal)
        return self

    def _on_signal(self, signum, _frame):
        self.received = signum

    def __exit__(self, *exc):
        for sig, old in self._old.items():
            signal.signal(sig, old)
        return False


def run_keyboard(fd: int, write: Callable[[str], None], publish: Callable[[List[float], List[int]], None],
                 teleop: Optional[KeyboardTeleop] = None, rate: float = 20.0,
                 clock: Callable[[], float] = time.monotonic,
                 status: Callable[[], str] = lambda: "",
                 should_stop: Callable[[], bool] = lambda: False) -> str:
    """Run keyboard teleoperation on terminal ``fd`` until a quit key, a signal or an error.

    Args:
        fd: the terminal (stdin).
        write: prints text on the terminal ("\\n" is sent as "\\r\\n": raw mode has no output
            processing).
        publish: sends one pad state (axes, buttons), e.g. as sensor_msgs/Joy.
        teleop: the key mapping (default: :class:`KeyboardTeleop` with its defaults).
        rate: Hz of the steady stream (> 0).
        clock: seconds, monotonic.
        status: extra text for the status line (e.g. the automatic wrist state).
        should_stop: polled every cycle (e.g. ``rospy.is_shutdown``).

    Returns:
        Why it ended: "quit key", "signal <name>", "terminal closed", "shutdown".

    Raises:
        NotATerminal: ``fd`` is not a terminal (nothing was changed or published).
        Exception: whatever ``publish`` or ``write`` raised -- after the terminal was restored.
    """
    if not rate > 0:
        raise ValueError(f"rate must be > 0 Hz, got {rate!r}")
    teleop = teleop or KeyboardTeleop()
    period = 1.0 / rate
    terminal = RawTerminal(fd)

    def out(text: str) -> None:
        write(text.replace("\r\n", "\n").replace("\n", "\r\n"))

    reason = "quit key"
    with _Signals() as signals:
        error = None
        try:
            with terminal:
                reason = _loop(fd, out, publish, teleop, period, clock, status, should_stop, signals)
        except BaseException as err:   # noqa: B036 -- re-raised below, after the release
            error = err
            raise
        finally:
            try:
                publish(*teleop.released())
            except Exception:
                if error is None:
                    raise
        out(f"\nkeyboard_teleop: stopped ({reason}); the arm was sent a released pad\n")
    return reason


def _loop(fd, out, publish, teleop, period, clock, status, should_stop, signals) -> str:
    """The raw-mode part of :func:`run_keyboard`; returns why it ended."""
    out("keyboard_teleop: drive the wrist camera; keys act while held (repeating) and stop "
        f"{teleop.config.hold_time:g} s after the last repeat\n" + HELP + "\n")
    reader = KeyReader(fd)
    last_pub, shown = None, None
    while True:
        if signals.received is not None:
            return f"signal {signal.Signals(signals.received).name}"
        if should_stop():
            return "shutdown"
        now = clock()
        wait = 0.0 if last_pub is None else last_pub + period - now
        try:
            keys = reader.read(wait)
        except EOFError:
            return "terminal closed"
        now = clock()
        for key in keys:
            teleop.press(key, now)
        if teleop.quit_requested:
            return "quit key"
        if keys or last_pub is None or now >= last_pub + period:
            publish(*teleop.pad(now))
            last_pub = now
        line = f"speed {teleop.speed:4.0%}  {status()}  {teleop.last_action}".rstrip()
        if line != shown:
            out("\r\x1b[K" + line)
            shown = line
