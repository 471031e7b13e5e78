"""keyboard_teleop's terminal loop for real, on a pseudo-terminal: keys in -> pad states out, the
key map on screen, motion only while keys repeat, and on every exit path (q, Ctrl-C as a key,
SIGTERM, SIGINT, SIGHUP, an exception) a released pad and the terminal's attributes exactly as
before. Plus the key decoder and the refusal to run without a terminal."""
import json
import os
import select
import signal
import subprocess
import sys
import termios
import threading
import time

import pytest

from fastorient.teleop.keyboard import DEADMAN, GRASP, PAD
from fastorient.teleop.terminal import NotATerminal, decode_keys, run_keyboard

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")

# The child: run_keyboard on its stdin (the pty's slave), each pad state as a JSON line on a pipe.
CHILD = r"""
import json, os, sys
from fastorient.teleop.terminal import run_keyboard
out_fd, fail_at = int(sys.argv[1]), int(sys.argv[2])
calls = [0]
def publish(axes, buttons):
    calls[0] += 1
    if calls[0] == fail_at:
        raise RuntimeError("the publisher broke")
    os.write(out_fd, (json.dumps([axes, buttons]) + "\n").encode())
reason = run_keyboard(0, lambda text: os.write(1, text.encode()), publish, rate=20.0)
os.write(out_fd, (json.dumps({"reason": reason}) + "\n").encode())
"""


class Pty:
    """A child running CHILD on a fresh pseudo-terminal; collects its screen and its pads."""

    def __init__(self, fail_at=0):
        self.master, self.slave = os.openpty()
        self.before = termios.tcgetattr(self.slave)
        r, w = os.pipe()
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [os.path.join(ROOT, "src")] + os.environ.get("PYTHONPATH", "").split(os.pathsep)))
        self.proc = subprocess.Popen([sys.executable, "-c", CHILD, str(w), str(fail_at)],
                                     stdin=self.slave, stdout=self.slave, stderr=subprocess.PIPE,
                                     pass_fds=(w,), env=env, start_new_session=True)
        os.close(w)
        self.pipe = os.fdopen(r, "r")
        self.screen, self.pads, self.end = "", [], None
        self._stop = threading.Event()
        self._threads = [threading.Thread(target=self._read_screen, daemon=True),
                         threading.Thread(target=self._read_pads, daemon=True)]
        for t in self._threads:
            t.start()

    def _read_screen(self):
        while not self._stop.is_set():
            if select.select([self.master], [], [], 0.05)[0]:
                try:
                    self.screen += os.read(self.master, 4096).decode(errors="replace")
                except OSError:
                    return

    def _read_pads(self):
        for line in self.pipe:
            item = json.loads(line)
            if isinstance(item, dict):
                self.end = item["reason"]
            else:
                self.pads.append(item)

    def wait_for(self, pred, seconds=10.0):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            if pred():
                return True
            time.sleep(0.01)
        return pred()

    def type(self, data):
        os.write(self.master, data)

    def finish(self, seconds=10.0):
        code = self.proc.wait(seconds)
        self._threads[1].join(5.0)
        after = termios.tcgetattr(self.slave)
        self._stop.set()
        self._threads[0].join(2.0)
        stderr = self.proc.stderr.read().decode()
        for fd in (self.master, self.slave):
            os.close(fd)
        return code, after, stderr


def released(pad):
    return pad == [[0.0] * PAD["axes_count"], [0] * PAD["buttons_count"]]


def start_and_drive():
    p = Pty()
    assert p.wait_for(lambda: "w / s" in p.screen and "grasp" in p.screen), f"no key map: {p.screen!r}"
    assert termios.tcgetattr(p.slave) != p.before, "the terminal is not in raw mode"
    assert p.wait_for(lambda: p.pads), "nothing published"
    p.type(b"w")
    assert p.wait_for(lambda: any(b[DEADMAN] == 1 and a[1] > 0 for a, b in p.pads)), p.pads[-3:]
    # One key, no repeats: zero after hold_time (0.3 s), while the stream goes on.
    n = len(p.pads)
    assert p.wait_for(lambda: any(released(q) for q in p.pads[n:])), "a single key kept moving"
    p.type(b"\x1b[C")          # right arrow: camera +x = axis 0 negative
    assert p.wait_for(lambda: any(b[DEADMAN] == 1 and a[0] < 0 for a, b in p.pads)), p.pads[-3:]
    p.type(b"g")
    assert p.wait_for(lambda: any(b[GRASP] == 1 for _, b in p.pads))
    return p


@pytest.mark.parametrize("how", ["q", "ctrl-c key", "SIGTERM", "SIGINT", "SIGHUP"])
def test_keys_in_pads_out_and_the_terminal_restored(how):
    p = start_and_drive()
    p.type(b"d")                                      # moving when it is told to stop
    assert p.wait_for(lambda: p.pads[-1][1][DEADMAN] == 1)
    if how == "q":
        p.type(b"q")
    elif how == "ctrl-c key":
        p.type(b"\x03")                               # raw mode: Ctrl-C arrives as a byte
    else:
        p.proc.send_signal(getattr(signal, how))
    code, after, stderr = p.finish()
    assert code == 0, stderr
    assert after == p.before, "the terminal's attributes changed"
    assert released(p.pads[-1]), f"the last pad was not released: {p.pads[-1]}"
    assert p.end == ("quit key" if how in ("q", "ctrl-c key") else f"signal {how}")
    assert "stopped" in p.screen


def test_an_exception_restores_the_terminal_and_releases():
    p = Pty(fail_at=5)                                 # the 5th publish raises
    code, after, stderr = p.finish()
    assert code != 0 and "the publisher broke" in stderr
    assert after == p.before
    assert len(p.pads) == 5 and released(p.pads[-1]), p.pads   # 4 pads, then the release


def test_not_a_terminal_is_refused_before_anything_happens():
    r, w = os.pipe()
    published = []
    try:
        with pytest.raises(NotATerminal):
            run_keyboard(r, lambda s: None, lambda a, b: published.append((a, b)))
    finally:
        os.close(r)
        os.close(w)
    assert published == []


def test_keyboard_teleop_without_a_terminal_exits_with_a_clear_error():
    pytest.importorskip("rospy")
    pytest.importorskip("sensor_msgs.msg")
    out = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "keyboard_teleop")],
                         stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=60,
                         env=dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:1"))
    assert out.returncode == 2, out.stderr
    assert "stdin is not a terminal" in out.stderr and "rosrun fastorient keyboard_teleop" in out.stderr


def test_decode_keys():
    assert decode_keys("wA\x1b[A\x1b[B\x1bOC\x1b[1;5D") == ["w", "A", "up", "down", "right", "left"]
    assert decode_keys("\x1b[15~g") == ["g"]          # F5 dropped
    assert decode_keys("\x1b") == ["\x1b"] and decode_keys("\x1bq") == ["\x1b", "q"]
    assert decode_keys("a\x1b[1;") == ["a"]          # truncated sequence dropped
