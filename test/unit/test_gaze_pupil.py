"""Pupil Capture's network API: the client against the stand-in (real sockets on loopback), the
message format on the wire, malformed messages, a silent tracker and a restarted one."""
import math
import time

import msgpack
import pytest
import zmq

from fastorient.gaze.pupil import (PupilClient, ProtocolError, decode_surface_message, parse_remote)
from fastorient.gaze.pupil_standin import PupilCaptureStandIn
from fastorient.gaze.sample import GazeSample, SourceClock


def _read_until(client, n, timeout=5.0):
    got, deadline = [], time.monotonic() + timeout
    while len(got) < n and time.monotonic() < deadline:
        got += client.read(timeout=0.05)
    return got


def _subscribed(tracker, client, name="table", timeout=5.0):
    """Publish probes until the client's SUB socket receives one (ZeroMQ's slow joiner)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        tracker.publish_surface(name, [GazeSample(0.5, 0.5, 1.0, True, -1.0)])
        if [s for s in client.read(timeout=0.05) if s.timestamp == -1.0]:
            client.read(timeout=0.05)  # drain the other probes
            return True
    return False


@pytest.fixture
def tracker():
    with PupilCaptureStandIn(remote_port=0) as t:
        yield t


def test_pupil_remote_answers_sub_port_as_a_string(tracker):
    ctx = zmq.Context()
    req = ctx.socket(zmq.REQ)
    req.setsockopt(zmq.RCVTIMEO, 2000)
    req.connect(tracker.remote_address)
    req.send_string("SUB_PORT")
    assert req.recv_string() == str(tracker.pub_port)
    req.send_string("t")
    assert float(req.recv_string()) > 0
    req.send_string("R")
    assert req.recv_string() == "Unknown command."
    req.close(linger=0)
    ctx.term()


def test_the_wire_format_is_pupils_two_frame_surface_message(tracker):
    """A plain pyzmq/msgpack subscriber (as in Pupil's own examples) reads the stand-in."""
    ctx = zmq.Context()
    sub = ctx.socket(zmq.SUB)
    sub.connect(f"tcp://127.0.0.1:{tracker.pub_port}")
    sub.subscribe("surface")
    deadline = time.monotonic() + 5
    frames = None
    while frames is None and time.monotonic() < deadline:
        tracker.publish_surface("table", [GazeSample(0.25, 0.75, 0.9, True, 3.5)])
        if sub.poll(50):
            frames = sub.recv_multipart()
    sub.close(linger=0)
    ctx.term()
    assert frames is not None and len(frames) == 2
    assert frames[0] == b"surfaces.table"
    msg = msgpack.loads(frames[1], raw=False)
    assert msg["name"] == "table"
    item = msg["gaze_on_surfaces"][0]
    assert item["norm_pos"] == [0.25, 0.75] and item["confidence"] == 0.9
    assert item["on_surf"] is True and item["timestamp"] == 3.5


def test_client_receives_the_samples_in_order(tracker):
    logs = []
    client = PupilClient(tracker.remote_address, "table", log=lambda lvl, text: logs.append(text))
    try:
        assert client.read(timeout=0.05) == []          # connects; nothing yet
        assert client.connected and client.sub_port == tracker.pub_port
        assert _subscribed(tracker, client)
        sent = [GazeSample(0.1 * i, 0.2, 0.8, True, 10.0 + i / 120) for i in range(8)]
        tracker.publish_surface("table", sent[:4])
        tracker.publish_surface("table", sent[4:])
        got = _read_until(client, 8)
        assert got == sent
        assert any("connected to Pupil Capture" in text for text in logs)
    finally:
        client.close()


def test_other_surfaces_are_ignored(tracker):
    client = PupilClient(tracker.remote_address, "table")
    try:
        client.read(timeout=0.05)
        assert _subscribed(tracker, client)
        tracker.publish_surface("screen", [GazeSample(0.3, 0.3, 1.0, True, 1.0)])
        tracker.publish_surface("table", [GazeSample(0.6, 0.4, 1.0, True, 2.0)])
        got = _read_until(client, 1)
        time.sleep(0.1)
        got += client.read(timeout=0.05)
        assert [s.timestamp for s in got] == [2.0]
        assert "screen" in client.other_surfaces
    finally:
        client.close()


def test_malformed_messages_are_counted_and_skipped(tracker):
    client = PupilClient(tracker.remote_address, "table")
    try:
        client.read(timeout=0.05)
        assert _subscribed(tracker, client)
        tracker.publish_raw([b"surfaces.table"])                         # one frame
        tracker.publish_raw([b"surfaces.table", b"\xc1\xc1 not msgpack"])
        tracker.publish_raw([b"surfaces.table", msgpack.packb([1, 2, 3])])
        tracker.publish_raw([b"surfaces.table", msgpack.packb(
            {"name": "table", "gaze_on_surfaces": [{"norm_pos": [0.5], "confidence": 1.0, "timestamp": 1.0},
                                                   {"norm_pos": [0.5, float("nan")], "confidence": 1, "timestamp": 1},
                                                   {"norm_pos": [0.5, 0.5], "confidence": 0.7, "timestamp": 7.0}]})])
        got = _read_until(client, 1)
        assert [(s.x, s.y, s.timestamp, s.on_surf) for s in got] == [(0.5, 0.5, 7.0, True)]
        assert client.malformed == 5
    finally:
        client.close()


def test_decode_fills_on_surf_and_the_message_timestamp():
    payload = msgpack.packb({"name": "t", "timestamp": 4.0, "gaze_on_surfaces": [
        {"norm_pos": [1.2, 0.5], "confidence": 1.5}]})
    name, samples, bad = decode_surface_message([b"surfaces.t", payload])
    assert name == "t" and bad == 0
    assert samples == [GazeSample(1.2, 0.5, 1.0, False, 4.0)]   # off the surface, confidence clipped
    bare = msgpack.packb({"name": "t", "gaze_on_surfaces": [{"norm_pos": [0.2, 0.3], "confidence": 0.9}]})
    (_, [sample], _) = decode_surface_message([b"surfaces.t", bare])
    assert sample.on_surf and math.isnan(sample.timestamp)            # no timestamp at all: NaN
    with pytest.raises(ProtocolError, match="topic"):
        decode_surface_message([b"gaze.3d.0.", payload])
    with pytest.raises(ProtocolError, match="gaze_on_surfaces"):
        decode_surface_message([b"surfaces.t", msgpack.packb({"name": "t"})])


def test_a_dead_tracker_gives_nothing_and_the_client_keeps_retrying():
    logs = []
    with PupilCaptureStandIn(remote_port=0) as probe:
        port = probe.remote_port          # a port nobody answers on once closed
    client = PupilClient(f"tcp://127.0.0.1:{port}", request_timeout=0.2, retry_period=0.2,
                         log=lambda lvl, text: logs.append((lvl, text)))
    try:
        t0 = time.monotonic()
        assert client.read(timeout=0.05) == []
        assert not client.connected
        assert time.monotonic() - t0 < 1.0
        assert [lvl for lvl, _ in logs] == ["warn"] and "did not answer" in logs[0][1]
        client.read(timeout=0.3)
        assert len(logs) == 1             # the failure is said once, not at every attempt
    finally:
        client.close()


def test_a_restarted_tracker_is_reconnected_and_logged():
    logs = []
    first = PupilCaptureStandIn(remote_port=0)
    port = first.remote_port
    client = PupilClient(first.remote_address, "table", reconnect_after=0.3, retry_period=0.1,
                         request_timeout=0.2, log=lambda lvl, text: logs.append(text))
    try:
        client.read(timeout=0.05)
        assert _subscribed(first, client)
        old_pub = client.sub_port
        first.close()
        second = PupilCaptureStandIn(remote_port=port)   # Pupil Capture restarted: a new SUB port
        try:
            deadline = time.monotonic() + 5
            while client.reconnects == 0 and time.monotonic() < deadline:
                client.read(timeout=0.05)
            assert client.reconnects == 1 and client.sub_port == second.pub_port != old_pub
            assert any("reconnected" in text for text in logs)
            assert _subscribed(second, client)
        finally:
            second.close()
    finally:
        client.close()


def test_parse_remote():
    assert parse_remote("tcp://10.0.0.5:50020") == ("10.0.0.5", 50020)
    for bad in ("127.0.0.1:50020", "udp://1.2.3.4:5", "tcp://host"):
        with pytest.raises(ValueError, match="tcp://HOST:PORT"):
            parse_remote(bad)


def test_source_clock_takes_the_least_delayed_sample_and_resets_on_a_jump():
    clock = SourceClock(window=5.0, jump=1.0)
    with pytest.raises(ValueError):
        clock.to_local(1.0)
    clock.observe(100.0, 1000.05)
    assert clock.to_local(100.0) == pytest.approx(1000.05)
    clock.observe(100.1, 1000.12)                                # less delayed: offset 900.02
    assert clock.to_local(100.1) == pytest.approx(1000.12)
    assert clock.to_local(100.0) == pytest.approx(1000.02)
    clock.observe(100.2, 1000.30)                                # a late one keeps the offset
    assert clock.to_local(100.2) == pytest.approx(1000.22)
    clock.observe(3.0, 1000.40)                                  # the tracker restarted
    assert clock.to_local(3.0) == pytest.approx(1000.40) and clock.resets == 1


def test_a_silent_tracker_is_said_once_and_not_reconnected(tracker):
    logs = []
    client = PupilClient(tracker.remote_address, "table", reconnect_after=0.2,
                         log=lambda lvl, text: logs.append(text))
    try:
        client.read(timeout=0.05)
        assert client.connected
        deadline = time.monotonic() + 1.2
        while time.monotonic() < deadline:
            client.read(timeout=0.05)
        silent = [text for text in logs if "sent no surface gaze" in text]
        assert len(silent) == 1 and client.reconnects == 0 and client.connected
        assert _subscribed(tracker, client)          # the same socket still receives
    finally:
        client.close()


def test_a_closed_tracker_is_reconnected_when_it_comes_back():
    logs = []
    first = PupilCaptureStandIn(remote_port=0)
    port, pub = first.remote_port, first.pub_port
    client = PupilClient(first.remote_address, "table", reconnect_after=0.2, retry_period=0.1,
                         request_timeout=0.2, log=lambda lvl, text: logs.append(text))
    try:
        client.read(timeout=0.05)
        assert _subscribed(first, client)
        first.close()
        deadline = time.monotonic() + 3
        while client.connected and time.monotonic() < deadline:
            client.read(timeout=0.05)
        assert not client.connected and any("reconnecting" in text for text in logs)
        second = PupilCaptureStandIn(remote_port=port, pub_port=pub)   # back on the same ports
        try:
            deadline = time.monotonic() + 5
            while client.reconnects == 0 and time.monotonic() < deadline:
                client.read(timeout=0.05)
            assert client.reconnects == 1 and any("reconnected" in text for text in logs)
            assert _subscribed(second, client)
        finally:
            second.close()
    finally:
        client.close()
