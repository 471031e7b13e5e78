"""A Pupil Capture stand-in: Pupil Remote and surface gaze on the same network API (no ROS).

It is the simulated gaze user's eye tracker and the tests' one, so that they run the real client
(:class:`fastorient.gaze.pupil.PupilClient`) over real sockets:

- a REP socket (Pupil Remote) on ``remote_port`` answers ``SUB_PORT`` with the publisher's port
  as a string, ``PUB_PORT`` with the same port, ``t`` with the stand-in's clock and ``v`` with a
  version string; anything else gets ``Unknown command.``;
- a PUB socket on that port sends two-frame messages: the topic ``surfaces.<name>`` and a msgpack
  map with ``topic``, ``name``, ``timestamp``, ``gaze_on_surfaces`` (maps with ``topic``,
  ``norm_pos`` [x, y] with the origin at the bottom left, ``confidence``, ``on_surf``,
  ``base_data`` and ``timestamp``) and an empty ``fixations_on_surfaces``, as Pupil Capture's
  Surface Tracker publishes them once per scene-camera frame.

Pupil Remote runs on a thread of its own; :meth:`publish_surface` is called from one thread (the
owner's). Usage::

    with PupilCaptureStandIn(remote_port=0) as tracker:        # 0 = any free port
        client = PupilClient(tracker.remote_address, "table")
        tracker.publish_surface("table", [GazeSample(0.4, 0.6, 0.95, True, 12.0)])
"""
from __future__ import annotations

import threading
import time
from typing import Iterable, Optional

import msgpack
import zmq

from fastorient.gaze.sample import GazeSample

VERSION = "3.5.1-fastorient-standin"


def surface_payload(name: str, samples: Iterable[GazeSample], timestamp: float) -> dict:
    """The msgpack map of one ``surfaces.<name>`` message."""
    gaze = [{"topic": "gaze.3d.01._on_surface", "norm_pos": [float(s.x), float(s.y)],
             "confidence": float(s.confidence), "on_surf": bool(s.on_surf),
             "base_data": ["gaze.3d.01.", float(s.timestamp)], "timestamp": float(s.timestamp)}
            for s in samples]
    return {"topic": f"surfaces.{name}", "name": name, "uid": f"{name}-standin",
            "timestamp": float(timestamp), "gaze_on_surfaces": gaze, "fixations_on_surfaces": [],
            "is_on_screen": True}


class PupilCaptureStandIn:
    """Pupil Remote (REP) + the IPC publisher (PUB) on loopback.

    Args:
        host: the address both sockets bind (loopback by default).
        remote_port: Pupil Remote's port (0 = a free one: see :attr:`remote_port`).
        pub_port: the publisher's port (0 = a free one).
        clock: the stand-in's clock for ``t`` (Pupil time; default time.monotonic).

    Raises:
        zmq.ZMQError: a port already in use.
    """

    def __init__(self, host: str = "127.0.0.1", remote_port: int = 50020, pub_port: int = 0,
                 clock=time.monotonic):
        self.host = host
        self._clock = clock
        self._ctx = zmq.Context()
        self._pub = self._ctx.socket(zmq.PUB)
        self._pub.setsockopt(zmq.LINGER, 0)
        self.pub_port = self._bind(self._pub, pub_port)
        self._rep = self._ctx.socket(zmq.REP)
        self._rep.setsockopt(zmq.LINGER, 0)
        try:
            self.remote_port = self._bind(self._rep, remote_port)
        except zmq.ZMQError:
            self._pub.close(linger=0)
            self._rep.close(linger=0)
            self._ctx.term()
            raise
        self._stop = threading.Event()
        self.requests = 0
        self.published = 0
        self._thread = threading.Thread(target=self._serve, name="pupil-remote-standin", daemon=True)
        self._thread.start()

    def _bind(self, socket, port: int) -> int:
        if int(port) == 0:
            return socket.bind_to_random_port(f"tcp://{self.host}")
        socket.bind(f"tcp://{self.host}:{int(port)}")
        return int(port)

    @property
    def remote_address(self) -> str:
        """``tcp://host:remote_port``: what a client's ``remote`` is set to."""
        return f"tcp://{self.host}:{self.remote_port}"

    def _serve(self) -> None:
        # The REP socket is used by this thread only (zmq sockets are not thread-safe).
        while not self._stop.is_set():
            if not self._rep.poll(100):
                continue
            try:
                request = self._rep.recv_string(zmq.NOBLOCK)
            except (zmq.Again, UnicodeDecodeError):
                continue
            except zmq.ZMQError:
                return
            self.requests += 1
            if request in ("SUB_PORT", "PUB_PORT"):
                answer = str(self.pub_port)
            elif request == "t":
                answer = repr(float(self._clock()))
            elif request == "v":
                answer = VERSION
            else:
                answer = "Unknown command."
            try:
                self._rep.send_string(answer)
            except zmq.ZMQError:
                return

    def publish_surface(self, name: str, samples: Iterable[GazeSample],
                        timestamp: Optional[float] = None) -> None:
        """Send one ``surfaces.<name>`` message with these gaze samples."""
        samples = list(samples)
        if timestamp is None:
            timestamp = samples[-1].timestamp if samples else float(self._clock())
        payload = msgpack.packb(surface_payload(name, samples, timestamp), use_bin_type=True)
        self._pub.send_multipart([f"surfaces.{name}".encode("utf-8"), payload])
        self.published += 1

    def publish_raw(self, frames) -> None:
        """Send arbitrary frames (tests of the client's handling of bad messages)."""
        self._pub.send_multipart([bytes(f) for f in frames])

    def close(self) -> None:
        """Stop Pupil Remote and close both sockets."""
        self._stop.set()
        self._thread.join(timeout=2.0)
        self._rep.close(linger=0)
        self._pub.close(linger=0)
        self._ctx.term()

    def __enter__(self) -> "PupilCaptureStandIn":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


__all__ = ["PupilCaptureStandIn", "surface_payload", "VERSION"]
