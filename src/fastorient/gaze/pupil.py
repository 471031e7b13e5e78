"""Pupil Capture's network API: surface gaze from the Surface Tracker (pyzmq + msgpack, no ROS).

The protocol, as Pupil Labs documents it for Pupil Core:

1. a REQ socket to Pupil Remote (default ``tcp://127.0.0.1:50020``) sends ``SUB_PORT`` and reads
   the port of the IPC backbone's publisher, as a string;
2. a SUB socket connects to that port on the same host and subscribes to ``surface``;
3. each message has (at least) two frames: the topic, ``surfaces.<name>``, and a msgpack map with
   ``name`` and ``gaze_on_surfaces``: a list of maps with ``norm_pos`` ([x, y], surface
   coordinates, origin bottom-left), ``confidence``, ``on_surf`` and ``timestamp`` (Pupil time).

:class:`PupilClient` keeps the surface named ``surface_name`` ('' = any). Every call of
:meth:`PupilClient.read` returns the samples that arrived; when the tracker stays silent for
``reconnect_after`` seconds it asks Pupil Remote for the port again: a new port (Pupil Capture
restarted) or no answer (closed) reconnects, the same port means the surface is out of view;
each is said through ``log``. A malformed message
is counted and skipped, never raised.

Usage::

    client = PupilClient("tcp://127.0.0.1:50020", surface_name="table", log=print)
    while True:
        for s in client.read(timeout=0.1):      # GazeSample(x, y, confidence, on_surf, timestamp)
            ...
"""
from __future__ import annotations

import math
import time
from typing import Callable, Optional
from urllib.parse import urlparse

import msgpack
import zmq

from fastorient.gaze.sample import GazeSample, on_surface

#: Pupil Remote's default address.
DEFAULT_REMOTE = "tcp://127.0.0.1:50020"
#: The subscription prefix (the Surface Tracker's topics are ``surfaces.<name>``).
SURFACE_TOPIC = "surface"


class ProtocolError(ValueError):
    """A message that does not follow the surface message format."""


def parse_remote(address: str) -> tuple[str, int]:
    """``tcp://host:port`` -> (host, port); ValueError otherwise."""
    url = urlparse(address)
    if url.scheme != "tcp" or not url.hostname or url.port is None:
        raise ValueError(f"Pupil Remote address must be tcp://HOST:PORT, got {address!r}")
    return url.hostname, int(url.port)


def _number(value, what) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ProtocolError(f"{what} must be a number, got {value!r}")
    return float(value)


def decode_surface_message(frames, surface_name: str = "") -> tuple[str, list[GazeSample], int]:
    """One surface message -> (surface name, samples, malformed samples skipped).

    Args:
        frames: the message's frames (bytes): topic, msgpack payload[, extra frames].
        surface_name: keep only this surface ('' = any); another surface gives no samples.

    Raises:
        ProtocolError: not a surface message (fewer than two frames, another topic, a payload
            that is not a msgpack map with ``name`` and a ``gaze_on_surfaces`` list).
    """
    if len(frames) < 2:
        raise ProtocolError(f"a surface message has two frames, got {len(frames)}")
    try:
        topic = bytes(frames[0]).decode("utf-8")
    except UnicodeDecodeError as err:
        raise ProtocolError(f"topic is not UTF-8: {err}") from None
    if not topic.startswith("surfaces."):
        raise ProtocolError(f"topic {topic!r} is not surfaces.<name>")
    try:
        payload = msgpack.unpackb(bytes(frames[1]), raw=False, strict_map_key=False)
    except Exception as err:  # msgpack raises several types for bad data
        raise ProtocolError(f"payload is not msgpack: {err}") from None
    if not isinstance(payload, dict):
        raise ProtocolError(f"payload must be a map, got {type(payload).__name__}")
    name = payload.get("name", topic[len("surfaces."):])
    if not isinstance(name, str):
        raise ProtocolError(f"name must be a string, got {name!r}")
    gaze = payload.get("gaze_on_surfaces")
    if not isinstance(gaze, (list, tuple)):
        raise ProtocolError("gaze_on_surfaces must be a list")
    if surface_name and name != surface_name:
        return name, [], 0
    default_ts = payload.get("timestamp")
    samples, bad = [], 0
    for item in gaze:
        try:
            samples.append(_sample(item, default_ts))
        except ProtocolError:
            bad += 1
    return name, samples, bad


def _sample(item, default_ts) -> GazeSample:
    if not isinstance(item, dict):
        raise ProtocolError("a gaze item must be a map")
    pos = item.get("norm_pos")
    if not isinstance(pos, (list, tuple)) or len(pos) != 2:
        raise ProtocolError(f"norm_pos must be [x, y], got {pos!r}")
    x, y = _number(pos[0], "norm_pos x"), _number(pos[1], "norm_pos y")
    conf = _number(item.get("confidence"), "confidence")
    raw_ts = item.get("timestamp", default_ts)
    ts = math.nan if raw_ts is None else _number(raw_ts, "timestamp")   # none: the arrival time
    if not all(math.isfinite(v) for v in (x, y, conf)) or math.isinf(ts):
        raise ProtocolError("non-finite value")
    on_surf = item.get("on_surf")
    on_surf = on_surface(x, y) if on_surf is None else bool(on_surf)
    return GazeSample(x, y, min(max(conf, 0.0), 1.0), on_surf, ts)


class PupilClient:
    """Surface gaze from Pupil Capture (Pupil Remote + the IPC backbone's publisher).

    Args:
        remote: Pupil Remote's address, ``tcp://HOST:PORT``.
        surface_name: the Surface Tracker's surface to keep ('' = any).
        request_timeout: [s] Pupil Remote must answer ``SUB_PORT`` within this.
        reconnect_after: [s] no message for this long: ask for the port again (and reconnect
            when it changed or Pupil Remote is gone).
        retry_period: [s] between connection attempts while Pupil Capture does not answer.
        log: ``f(level, text)`` with level "info" or "warn" (connections, reconnects, errors).
        clock: monotonic seconds (tests pass their own).
        context: a zmq.Context to use (default: a new one, terminated by :meth:`close`).

    Raises:
        ValueError: a bad address or setting.
    """

    def __init__(self, remote: str = DEFAULT_REMOTE, surface_name: str = "",
                 request_timeout: float = 1.0, reconnect_after: float = 2.0,
                 retry_period: float = 1.0, log: Optional[Callable[[str, str], None]] = None,
                 clock: Callable[[], float] = time.monotonic, context: Optional[zmq.Context] = None):
        self.host, self.port = parse_remote(remote)
        for name, value in (("request_timeout", request_timeout), ("reconnect_after", reconnect_after),
                            ("retry_period", retry_period)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        self.remote = remote
        self.surface_name = surface_name
        self.request_timeout = float(request_timeout)
        self.reconnect_after = float(reconnect_after)
        self.retry_period = float(retry_period)
        self._log = log or (lambda level, text: None)
        self._clock = clock
        self._own_context = context is None
        self._ctx = context or zmq.Context()
        self._sub: Optional[zmq.Socket] = None
        self._next_attempt = -math.inf
        self._next_check = -math.inf
        self._silence_said = False
        self._last_message = None
        self._ever_connected = False
        self._failing = False
        self.sub_port: Optional[int] = None
        self.reconnects = 0
        self.messages = 0
        self.malformed = 0
        self.other_surfaces: set = set()

    # ------------------------------------------------------------------ connection
    @property
    def connected(self) -> bool:
        """A SUB socket is open on the port Pupil Remote gave."""
        return self._sub is not None

    def _request_port(self) -> int:
        req = self._ctx.socket(zmq.REQ)
        req.setsockopt(zmq.LINGER, 0)
        ms = int(self.request_timeout * 1000)
        req.setsockopt(zmq.RCVTIMEO, ms)
        req.setsockopt(zmq.SNDTIMEO, ms)
        try:
            req.connect(self.remote)
            req.send_string("SUB_PORT")
            answer = req.recv_string()
        except zmq.Again:
            raise ConnectionError(f"Pupil Remote at {self.remote} did not answer SUB_PORT "
                                  f"within {self.request_timeout:g} s") from None
        finally:
            req.close(linger=0)
        try:
            port = int(answer.strip())
        except ValueError:
            raise ConnectionError(f"Pupil Remote answered SUB_PORT with {answer!r}, not a port") from None
        if not 0 < port < 65536:
            raise ConnectionError(f"Pupil Remote answered SUB_PORT with {port}, not a port")
        return port

    def connect(self) -> bool:
        """Ask Pupil Remote for the SUB port and subscribe; False (logged once) when it fails."""
        self._close_sub()
        self._next_attempt = self._clock() + self.retry_period
        try:
            port = self._request_port()
        except ConnectionError as err:
            if not self._failing:
                self._log("warn", f"{err}; retrying every {self.retry_period:g} s")
            self._failing = True
            return False
        sub = self._ctx.socket(zmq.SUB)
        sub.setsockopt(zmq.LINGER, 0)
        sub.setsockopt(zmq.RCVHWM, 1000)
        sub.connect(f"tcp://{self.host}:{port}")
        sub.setsockopt_string(zmq.SUBSCRIBE, SURFACE_TOPIC)
        self._sub, self.sub_port = sub, port
        self._last_message = self._clock()
        self._failing = False
        if self._ever_connected:
            self.reconnects += 1
            self._log("info", f"reconnected to Pupil Capture at {self.remote} (SUB port {port})")
        else:
            self._log("info", f"connected to Pupil Capture at {self.remote} (SUB port {port}), "
                              f"surface {self.surface_name or '(any)'!r}")
        self._ever_connected = True
        return True

    def _check_silent(self, now: float) -> bool:
        """Silent for ``reconnect_after``: ask Pupil Remote again. A new port (Pupil Capture
        restarted) reconnects; the same one means it runs but sends no surface gaze (the
        surface out of view): said once per silence. False when Pupil Remote does not answer."""
        self._next_check = now + self.reconnect_after
        try:
            port = self._request_port()
        except ConnectionError as err:
            self._log("warn", f"no surface gaze for {now - self._last_message:.1f} s and {err}: reconnecting")
            self._close_sub()
            self._failing = True
            self._next_attempt = now + self.retry_period
            return False
        if port != self.sub_port:
            self._log("warn", f"Pupil Capture's SUB port changed ({self.sub_port} -> {port}): reconnecting")
            return self.connect()
        if not self._silence_said:
            self._log("warn", f"Pupil Capture answers but sent no surface gaze for {now - self._last_message:.1f} s "
                              f"(is surface {self.surface_name or '(any)'!r} in the scene camera's view?)")
            self._silence_said = True
        return True

    def _close_sub(self) -> None:
        if self._sub is not None:
            self._sub.close(linger=0)
            self._sub = None

    def close(self) -> None:
        """Close the sockets (and the context if it is this client's)."""
        self._close_sub()
        if self._own_context:
            self._ctx.term()

    # ------------------------------------------------------------------ data
    def read(self, timeout: float = 0.1, max_messages: int = 200) -> list[GazeSample]:
        """The surface samples that arrive within ``timeout`` s (all waiting ones, at most
        ``max_messages`` messages); connects or reconnects when due."""
        now = self._clock()
        if self._sub is None:
            if now < self._next_attempt or not self.connect():
                time.sleep(max(0.0, min(timeout, self._next_attempt - now)))
                return []
        elif now - self._last_message > self.reconnect_after and now >= self._next_check:
            if not self._check_silent(now):
                return []
        samples: list[GazeSample] = []
        if not self._sub.poll(int(max(0.0, timeout) * 1000)):
            return samples
        for _ in range(max_messages):
            try:
                frames = self._sub.recv_multipart(zmq.NOBLOCK)
            except zmq.Again:
                break
            self._last_message = self._clock()
            self._silence_said = False
            self.messages += 1
            try:
                name, got, bad = decode_surface_message(frames, self.surface_name)
            except ProtocolError as err:
                self.malformed += 1
                self._log("warn", f"malformed surface message skipped: {err}")
                continue
            if bad:
                self.malformed += bad
                self._log("warn", f"{bad} malformed gaze item(s) skipped in surfaces.{name}")
            if self.surface_name and name != self.surface_name and name not in self.other_surfaces:
                self.other_surfaces.add(name)
                self._log("info", f"ignoring surface {name!r} (configured: {self.surface_name!r})")
            samples.extend(got)
        return samples


__all__ = ["PupilClient", "ProtocolError", "decode_surface_message", "parse_remote", "DEFAULT_REMOTE",
           "SURFACE_TOPIC"]
