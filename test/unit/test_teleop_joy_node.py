"""JoyNode's loop with a fake gamepad and no ROS master: initial state, coalescing, autorepeat,
the all-zero message on unplug, staying alive and reconnecting; joy's parameter names (``dev``,
with ``device`` as an alias) and the warning about unknown private parameters."""
import threading
import time

import pytest

rospy = pytest.importorskip("rospy")
pytest.importorskip("sensor_msgs.msg")

from fake_gamepad import ABS_RY, BTN_A, BTN_TL, FakePad  # noqa: E402
from fastorient.teleop.gamepad import (EV_ABS, EV_KEY, EV_SYN, SYN_REPORT, GamepadError,  # noqa: E402
                                       GamepadReader)


class FakePublisher:
    def __init__(self):
        self.msgs, self.lock = [], threading.Lock()

    def publish(self, msg):
        with self.lock:
            self.msgs.append((time.monotonic(), msg))

    def snapshot(self):
        with self.lock:
            return list(self.msgs)


def wait_for(pred, seconds=3.0):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if pred():
            return True
        time.sleep(0.01)
    return pred()


NS = "/teleop/joy_node"


@pytest.fixture
def params():
    return {"~dev": "fake", "~deadzone": 0.1, "~autorepeat_rate": 20.0,
            "~coalesce_interval": 0.001, "~retry_period": 0.05}


@pytest.fixture
def logs():
    return {"loginfo": [], "logerr": [], "logwarn": []}


@pytest.fixture
def node_env(monkeypatch, params, logs):
    from fastorient.ros import joy_node
    stop = threading.Event()
    monkeypatch.setattr(rospy, "get_param", lambda name, default=None: params.get(name, default))
    monkeypatch.setattr(rospy, "get_param_names",
                        lambda: ["/rosdistro", "/teleop/teleop_node/enable_button"] +
                        [NS + "/" + k[1:] for k in params])
    monkeypatch.setattr(rospy, "get_name", lambda: NS)
    monkeypatch.setattr(rospy, "is_shutdown", stop.is_set)
    monkeypatch.setattr(rospy, "sleep", lambda s: time.sleep(s))
    monkeypatch.setattr(rospy, "Publisher", lambda *a, **k: FakePublisher())
    for level in logs:
        monkeypatch.setattr(rospy, level, lambda fmt, *a, _l=level, **k: logs[_l].append(fmt % a))
    rospy.rostime.set_rostime_initialized(True)
    yield joy_node, stop
    stop.set()


def _reader():
    return GamepadReader("unused", opener=lambda spec: FakePad())


@pytest.mark.parametrize("given, device, which", [
    ({"~dev": "/dev/input/js1"}, "/dev/input/js1", "~dev='/dev/input/js1'"),
    ({"~device": "/dev/input/event3"}, "/dev/input/event3", "alias of joy's ~dev"),
    ({"~dev": "Xbox", "~device": "/dev/input/event3"}, "Xbox", "wins over ~device"),
    ({}, "", "first gamepad"),
])
def test_dev_is_joys_name_and_device_its_alias(node_env, params, logs, given, device, which):
    joy_node, _ = node_env
    params.pop("~dev")
    params.update(given)
    node = joy_node.JoyNode(reader=_reader())
    assert node.device == device
    assert any(which in line for line in logs["loginfo"]), logs["loginfo"]
    assert logs["logwarn"] == []


def test_unknown_private_parameters_are_warned_about(node_env, params, logs):
    joy_node, _ = node_env
    params.update({"~autorepeat": 20.0, "~sticky_buttons": True, "~dev/extra": 1})
    joy_node.JoyNode(reader=_reader())
    warned = " | ".join(logs["logwarn"])
    assert "~autorepeat: not a joy_node parameter" in warned and "autorepeat_rate" in warned
    assert "~sticky_buttons: a joy driver parameter this joy_node does not implement" in warned
    assert "enable_button" not in warned and "rosdistro" not in warned and "dev/extra" not in warned
    assert len(logs["logwarn"]) == 2


def test_joy_node_publishes_reconnects_and_releases(node_env):
    joy_node, stop = node_env
    pads = [FakePad(held=[BTN_TL])]

    def opener(spec):
        if not pads:
            raise GamepadError("no device at fake: is the gamepad plugged in?")
        return pads.pop(0)

    node = joy_node.JoyNode(reader=GamepadReader("fake", opener=opener))
    thread = threading.Thread(target=node.run, daemon=True)
    thread.start()
    pub = node.pub
    assert wait_for(lambda: pub.snapshot()), "no Joy after the device opened"
    first = pub.snapshot()[0][1]
    assert len(first.axes) == 8 and len(first.buttons) == 11 and first.buttons[4] == 1

    pad = node.reader._dev
    n = len(pub.snapshot())
    pad.push((EV_ABS, ABS_RY, -32768), (EV_KEY, BTN_A, 1), (EV_SYN, SYN_REPORT, 0))
    assert wait_for(lambda: any(m.buttons[0] == 1 and m.axes[4] == pytest.approx(1.0)
                                for _, m in pub.snapshot()[n:]))
    # Autorepeat: with nothing happening, messages keep coming (no rate asserted: a loaded
    # machine may run slow; the rate belongs in a benchmark).
    n = len(pub.snapshot())
    assert wait_for(lambda: len(pub.snapshot()) - n >= 4, seconds=5.0), "no autorepeat"

    # Small stick values fall in the deadzone.
    pad.push((EV_ABS, ABS_RY, -1000), (EV_SYN, SYN_REPORT, 0))
    assert wait_for(lambda: pub.snapshot()[-1][1].axes[4] == 0.0)

    pad.unplug()
    assert wait_for(lambda: not node.reader.connected or pads == [])
    assert wait_for(lambda: any(not any(m.buttons) and not any(m.axes) for _, m in pub.snapshot()))
    time.sleep(0.2)                      # retrying, alive, silent
    assert thread.is_alive()
    n = len(pub.snapshot())
    time.sleep(0.2)
    assert len(pub.snapshot()) == n, "published while the device was gone"
    pads.append(FakePad())
    assert wait_for(lambda: node.reader.connected and len(pub.snapshot()) > n), "did not reconnect"
    stop.set()
    thread.join(2.0)
    assert not thread.is_alive()
