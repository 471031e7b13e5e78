"""A Lab Streaming Layer gaze source: a stream of type ``Gaze`` with x and y channels (no ROS).

pylsl from PyPI ships liblsl in its wheel (``pylsl==1.18.6``, liblsl 1.18 here), so this source
works wherever the requirements install. The stream's x and y are surface coordinates, as
Pupil's Surface Tracker gives them (origin bottom-left, 0..1 on the surface); an optional
``confidence`` channel is used when the stream has one (otherwise every sample has confidence 1).
Channels are found by their labels (``<desc><channels><channel><label>``: ``x``/``norm_pos_x``,
``y``/``norm_pos_y``, ``confidence``), else x and y are channels 0 and 1. Timestamps are LSL's
``local_clock`` (with the inlet's clock correction).

:class:`LslGazeSource` has the same face as :class:`fastorient.gaze.pupil.PupilClient`:
:meth:`read` returns the samples that arrived; it resolves the stream when it has none, and
resolves it again (logged) when it stays silent for ``reconnect_after`` seconds.

Tests and machines without a network to discover streams on can keep LSL's discovery on this
machine with an ``lsl_api.cfg`` holding ``[multicast]`` ``ResolveScope = machine`` (point the
``LSLAPICFG`` variable at it).
"""
from __future__ import annotations

import math
import time
from typing import Callable, Optional

from fastorient.gaze.sample import GazeSample, on_surface

X_LABELS = ("x", "norm_pos_x", "gaze_x")
Y_LABELS = ("y", "norm_pos_y", "gaze_y")
CONFIDENCE_LABELS = ("confidence", "conf")


def _pylsl():
    try:
        import pylsl
    except ImportError as err:  # pragma: no cover - pinned in requirements.txt
        raise RuntimeError(f"~source lsl needs pylsl (requirements.txt pins it): {err}") from None
    return pylsl


def channel_indices(labels: list[str], count: int) -> tuple[int, int, Optional[int]]:
    """(x, y, confidence or None) channel indices from the channel labels.

    Raises:
        ValueError: fewer than two channels.
    """
    if count < 2:
        raise ValueError(f"a Gaze stream needs x and y channels, this one has {count}")
    low = [str(label).strip().lower() for label in labels]

    def find(names):
        return next((i for i, label in enumerate(low) if label in names), None)

    x, y = find(X_LABELS), find(Y_LABELS)
    if x is None or y is None:
        x, y = 0, 1
    return x, y, find(CONFIDENCE_LABELS)


class LslGazeSource:
    """Gaze samples from an LSL stream.

    Args:
        stream_type: the stream's type (``Gaze``).
        stream_name: its name, '' = the first stream of that type.
        resolve_timeout: [s] one attempt to find the stream waits this long.
        reconnect_after: [s] no sample for this long: resolve the stream again.
        log: ``f(level, text)``.
    """

    def __init__(self, stream_type: str = "Gaze", stream_name: str = "", resolve_timeout: float = 1.0,
                 reconnect_after: float = 2.0, log: Optional[Callable[[str, str], None]] = None,
                 clock: Callable[[], float] = time.monotonic):
        for name, value in (("resolve_timeout", resolve_timeout), ("reconnect_after", reconnect_after)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        self.pylsl = _pylsl()
        from pylsl.util import LostError
        self._lost_error = LostError
        self.stream_type, self.stream_name = stream_type, stream_name
        self.resolve_timeout, self.reconnect_after = float(resolve_timeout), float(reconnect_after)
        self._log = log or (lambda level, text: None)
        self._clock = clock
        self._inlet = None
        self._channels = (0, 1, None)
        self._last = None
        self._ever = False
        self._failing = False
        self.reconnects = 0

    @property
    def connected(self) -> bool:
        return self._inlet is not None

    def connect(self) -> bool:
        """Resolve the stream and open an inlet; False (logged once) when none is found."""
        self.close()
        pylsl = self.pylsl
        if self.stream_name:
            pred = f"type='{self.stream_type}' and name='{self.stream_name}'"
        else:
            pred = f"type='{self.stream_type}'"
        streams = pylsl.resolve_bypred(pred, 1, self.resolve_timeout)
        if not streams:
            if not self._failing:
                self._log("warn", f"no LSL stream with {pred} found; still looking")
            self._failing = True
            return False
        info = streams[0]
        inlet = pylsl.StreamInlet(info, max_buflen=5, recover=True,
                                  processing_flags=pylsl.proc_clocksync | pylsl.proc_monotonize)
        full = inlet.info(timeout=self.resolve_timeout)
        labels = []
        ch = full.desc().child("channels").child("channel")
        while not ch.empty():
            labels.append(ch.child_value("label"))
            ch = ch.next_sibling()
        try:
            self._channels = channel_indices(labels or [""] * full.channel_count(), full.channel_count())
        except ValueError as err:
            self._log("warn", f"LSL stream {info.name()!r} refused: {err}")
            inlet.close_stream()
            self._failing = True
            return False
        inlet.open_stream(timeout=self.resolve_timeout)
        self._inlet = inlet
        self._last = self._clock()
        self._failing = False
        x, y, c = self._channels
        what = "reconnected to" if self._ever else "connected to"
        if self._ever:
            self.reconnects += 1
        self._ever = True
        self._log("info", f"{what} LSL stream {info.name()!r} (type {info.type()}, "
                          f"{full.channel_count()} channels: x={x} y={y} confidence={c})")
        return True

    def read(self, timeout: float = 0.1) -> list[GazeSample]:
        """The samples that arrived within ``timeout`` s."""
        if self._inlet is None:
            if not self.connect():
                return []
        elif self._clock() - self._last > self.reconnect_after:
            self._log("warn", f"no LSL gaze for {self._clock() - self._last:.1f} s: resolving the stream again")
            if not self.connect():
                return []
        try:
            data, stamps = self._inlet.pull_chunk(timeout=max(0.0, timeout))
        except self._lost_error:
            self._log("warn", "LSL stream lost")
            self.close()
            return []
        if not stamps:
            return []
        self._last = self._clock()
        x, y, c = self._channels
        out = []
        for row, ts in zip(data, stamps):
            try:
                gx, gy = float(row[x]), float(row[y])
                conf = float(row[c]) if c is not None else 1.0
            except (TypeError, ValueError, IndexError):
                continue
            if not all(math.isfinite(v) for v in (gx, gy, conf, ts)):
                continue
            out.append(GazeSample(gx, gy, min(max(conf, 0.0), 1.0), on_surface(gx, gy), float(ts)))
        return out

    def close(self) -> None:
        if self._inlet is not None:
            try:
                self._inlet.close_stream()
            except Exception:  # a broken stream may refuse; it is dropped anyway
                pass
            self._inlet = None


__all__ = ["LslGazeSource", "channel_indices"]
