"""The Lab Streaming Layer source: a Gaze stream on this machine (discovery kept to it) is read
channel by label, with its confidence; a stream without labels takes x, y from channels 0, 1."""
import os
import tempfile
import time

import pytest

_CFG = os.path.join(tempfile.mkdtemp(prefix="lslcfg"), "lsl_api.cfg")
with open(_CFG, "w") as f:
    f.write("[multicast]\nResolveScope = machine\n[log]\nlevel = -2\n")
os.environ.setdefault("LSLAPICFG", _CFG)

pylsl = pytest.importorskip("pylsl")

from fastorient.gaze.lsl import LslGazeSource, channel_indices  # noqa: E402


def _outlet(name, labels):
    info = pylsl.StreamInfo(name, "Gaze", len(labels), 120, "float32", f"uid-{name}-{os.getpid()}")
    chans = info.desc().append_child("channels")
    for label in labels:
        if label:
            chans.append_child("channel").append_child_value("label", label)
    return pylsl.StreamOutlet(info)


def _read(source, n, timeout=8.0):
    got, deadline = [], time.monotonic() + timeout
    while len(got) < n and time.monotonic() < deadline:
        got += source.read(timeout=0.1)
    return got


def test_channel_indices():
    assert channel_indices(["confidence", "norm_pos_x", "norm_pos_y"], 3) == (1, 2, 0)
    assert channel_indices(["", ""], 2) == (0, 1, None)
    with pytest.raises(ValueError, match="x and y"):
        channel_indices(["x"], 1)


def test_reads_a_labelled_gaze_stream():
    outlet = _outlet("fo_gaze_labelled", ["confidence", "x", "y"])
    logs = []
    source = LslGazeSource(stream_name="fo_gaze_labelled", resolve_timeout=3.0,
                           log=lambda lvl, text: logs.append(text))
    try:
        deadline = time.monotonic() + 8
        while not source.connected and time.monotonic() < deadline:
            source.read(timeout=0.1)
        assert source.connected, logs
        time.sleep(0.3)
        rows = [[0.9, 0.25, 0.5], [0.3, 0.5, 0.75], [0.95, 1.5, 0.5]]
        for row in rows:
            outlet.push_sample(row)
        got = _read(source, 3)
        assert [(round(s.x, 3), round(s.y, 3), round(s.confidence, 3), s.on_surf) for s in got] == [
            (0.25, 0.5, 0.9, True), (0.5, 0.75, 0.3, True), (1.5, 0.5, 0.95, False)]
        assert got[0].timestamp <= got[1].timestamp <= got[2].timestamp
        assert any("connected to LSL stream 'fo_gaze_labelled'" in text for text in logs)
    finally:
        source.close()
        del outlet


def test_reads_an_unlabelled_stream_from_channels_0_and_1():
    outlet = _outlet("fo_gaze_plain", ["", ""])
    source = LslGazeSource(stream_name="fo_gaze_plain", resolve_timeout=3.0)
    try:
        deadline = time.monotonic() + 8
        while not source.connected and time.monotonic() < deadline:
            source.read(timeout=0.1)
        time.sleep(0.3)
        outlet.push_sample([0.125, 0.625])
        got = _read(source, 1)
        assert [(s.x, s.y, s.confidence) for s in got] == [(0.125, 0.625, 1.0)]
    finally:
        source.close()
        del outlet


def test_no_stream_is_said_once_and_gives_nothing():
    logs = []
    source = LslGazeSource(stream_name="fo_nobody_streams_this", resolve_timeout=0.2,
                           log=lambda lvl, text: logs.append(text))
    assert source.read(timeout=0.05) == [] and source.read(timeout=0.05) == []
    assert len(logs) == 1 and "no LSL stream" in logs[0]
