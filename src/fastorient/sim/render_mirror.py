"""RenderMirror: the wrist camera rendered on a second PyBullet client, in a process of its own. No ROS.

Why: a 640x480 wrist frame costs about 60 ms with the EGL plugin on Debian 12's Mesa and 180-240
ms on Debian 13's (``bench/bench_sim.py``). Rendered on the simulation thread, every frame stops
the physics, joint_states and tf for that long: longer than the arm bridge's 0.2 s joint_states
watchdog, so on a slow renderer the simulated arm kept stopping. A real arm goes on moving while
its camera exposes; with the mirror the simulated one does too.

How:

- **The log.** The world's client is a :class:`SceneLoggingClient`: once a sink is set, every
  call of :data:`SCENE_CALLS` (what builds or changes what a camera sees: loading bodies and
  textures, creating shapes, changing colours, removing bodies) is handed to it with its
  arguments and result, after it ran. Poses and joints are not logged: each frame carries them.
- **The mirror.** :class:`RenderMirror` starts ``python -m fastorient.sim.render_mirror``, which
  builds a second :class:`~fastorient.sim.world.SimWorld` (its construction makes the same calls
  as the first one's) and replays the log in order, so that every body, shape and texture gets
  the same id on both clients (checked: a different id stops the mirror). A process, not a
  thread: PyBullet lets go of the GIL inside its calls, and two EGL clients of one process share
  the plugin's GL state (a second client rendering in a thread crashed sim_node).
- **A frame.** :meth:`RenderMirror.request`, on the simulation thread, takes a snapshot (every
  body's base pose and joint positions, and the camera pose) and queues it behind the log; the
  mirror sets its bodies to it, renders with the world's own camera settings and sends the image
  back, which a thread of the owner's hands to ``deliver``. One frame at a time: while one is
  being rendered, ``request`` returns False and the camera rate drops, as it does on the
  simulation thread.
- **A safe state.** If the mirror cannot be built or fails (a renderer error, a replay out of
  step, the process gone), it stops, says why once through ``log`` and
  :attr:`RenderMirror.failed` is set; the owner (:class:`~fastorient.sim.runner.SimRunner`) then
  renders on the simulation thread again. The process ends with its owner's connection.

API::

    mirror = RenderMirror(world, log=print)   # before world.reset(): the log starts now
    world.reset("banana", "beige", "top")
    mirror.request(lambda rgb: publish(rgb))  # -> False while a frame is being rendered
    mirror.failed                             # None, or the error that stopped the mirror
    mirror.close()
"""
from __future__ import annotations

import copy
import logging
import queue
import signal
import socket
import subprocess
import sys
import threading
from multiprocessing.connection import Connection
from typing import Callable, Optional

import numpy as np

from fastorient.sim.bullet import BulletClient

LOG = logging.getLogger(__name__)

#: The PyBullet calls that build or change what a camera sees, replayed on the mirror.
SCENE_CALLS = frozenset({
    "loadURDF", "loadSDF", "loadMJCF", "loadTexture", "createCollisionShape",
    "createCollisionShapeArray", "createVisualShape", "createVisualShapeArray", "createMultiBody",
    "changeVisualShape", "removeBody", "removeCollisionShape", "removeVisualShape",
    "resetSimulation", "setAdditionalSearchPath"})


class SceneLoggingClient(BulletClient):
    """A BulletClient that hands every :data:`SCENE_CALLS` call to ``scene_sink`` (when set).

    ``scene_sink(name, args, kwargs, result)`` runs after the call succeeded, with copies of its
    arguments.
    """

    def __init__(self, *args, **kwargs):
        self.scene_sink: Optional[Callable] = None
        super().__init__(*args, **kwargs)

    def __getattr__(self, name):
        attribute = super().__getattr__(name)
        if name not in SCENE_CALLS:
            return attribute

        def logged(*args, **kwargs):
            result = attribute(*args, **kwargs)
            sink = self.scene_sink
            if sink is not None:
                sink(name, copy.deepcopy(args), copy.deepcopy(kwargs), result)
            return result
        return logged


def scene_state(bullet) -> list:
    """Every body's (id, base position, base orientation, joint positions): what a render shows.

    The one reading of a client's bodies: a mirror's frame carries it, and the world's render
    cache compares a flat vector of it (``SimWorld._state_signature``)."""
    state = []
    for i in range(bullet.getNumBodies()):
        body = bullet.getBodyUniqueId(i)
        pos, orn = bullet.getBasePositionAndOrientation(body)
        n = bullet.getNumJoints(body)
        joints = tuple(s[0] for s in bullet.getJointStates(body, range(n))) if n else ()
        state.append((body, pos, orn, joints))
    return state


def _flat(position, rotation, state) -> np.ndarray:
    parts = list(np.ravel(position)) + list(np.ravel(rotation))
    for _, pos, orn, joints in state:
        parts.extend(pos)
        parts.extend(orn)
        parts.extend(joints)
    return np.asarray(parts, dtype=float)


class RenderMirror:
    """The wrist camera of ``world`` rendered by a second client in a child process (module doc).

    Args:
        world: a :class:`~fastorient.sim.world.SimWorld` whose ``bullet`` is a
            :class:`SceneLoggingClient`, before its first ``reset`` (the log starts here).
        log: ``f(message)`` for the one message that says why the mirror stopped.
        build_timeout: [s] how long to wait for the mirror's world.
    """

    def __init__(self, world, log: Optional[Callable[[str], None]] = None,
                 build_timeout: float = 60.0):
        if not isinstance(world.bullet, SceneLoggingClient):
            raise TypeError("the world's client does not log its scene (SceneLoggingClient)")
        self.world = world
        self.log = log or LOG.error
        self.failed: Optional[BaseException] = None
        self.renders = 0              # images the mirror rendered (a reused one is not)
        self._outbox: queue.SimpleQueue = queue.SimpleQueue()
        self._busy = threading.Event()
        self._deliver: Optional[Callable] = None
        self._lock = threading.Lock()
        self._closing = False
        camera = world.camera
        spec = {"renderer": world.renderer, "width": camera.width, "height": camera.height,
                "near": camera.near, "far": camera.far,
                "projection": list(camera.projection_matrix),
                "tolerance": world.render_tolerance}
        ours, theirs = socket.socketpair()
        self._proc = subprocess.Popen([sys.executable, "-m", "fastorient.sim.render_mirror",
                                       str(theirs.fileno())], pass_fds=[theirs.fileno()],
                                      stdin=subprocess.DEVNULL, stdout=2)  # PyBullet's banners: stderr
        theirs.close()
        self._conn = Connection(ours.detach())
        world.bullet.scene_sink = self._record
        try:
            self._conn.send(spec)
            if not self._conn.poll(build_timeout):
                raise TimeoutError(f"the mirror world was not built in {build_timeout:g} s")
            answer = self._conn.recv()
            if answer[0] != "ready":
                raise RuntimeError(answer[1])
        except Exception as err:  # noqa: BLE001 -- any failure: the owner renders itself
            self._fail(err)
            return
        threading.Thread(target=self._send_loop, name="render_mirror_send", daemon=True).start()
        threading.Thread(target=self._receive_loop, name="render_mirror_receive", daemon=True).start()

    @property
    def busy(self) -> bool:
        """A frame is being rendered."""
        return self._busy.is_set()

    def _record(self, name, args, kwargs, result) -> None:
        if self.failed is None:
            self._outbox.put(("call", name, args, kwargs, result))

    def request(self, deliver: Callable[[np.ndarray], None]) -> bool:
        """Snapshot the scene now (on the simulation thread) and have it rendered.

        ``deliver(rgb)`` (HxWx3 uint8) runs on a thread of the mirror's once the image is ready.
        Returns False (nothing queued) while a frame is being rendered or once the mirror failed.
        """
        if self.failed is not None or self._busy.is_set():
            return False
        pose = self.world.camera_pose()
        state = scene_state(self.world.bullet)
        self._deliver = deliver
        self._busy.set()
        self._outbox.put(("render", pose.position, pose.rotation, state))
        return True

    def close(self, timeout: float = 5.0) -> None:
        """End the mirror's process (after the job in hand)."""
        self._closing = True
        if self.world.bullet is not None:
            self.world.bullet.scene_sink = None
        self._outbox.put(None)
        try:
            self._proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()
        self._conn.close()

    def _fail(self, err: BaseException) -> None:
        with self._lock:
            if self.failed is not None:
                return
            self.failed = err
        self._busy.clear()
        if self.world.bullet is not None:
            self.world.bullet.scene_sink = None
        self.log(f"render mirror stopped ({type(err).__name__}: {err}); "
                 "the wrist camera renders on the simulation thread from now on")
        if self._proc.poll() is None:
            self._proc.kill()

    def _send_loop(self) -> None:
        while True:
            job = self._outbox.get()
            try:
                self._conn.send(job)
            except (OSError, ValueError) as err:
                if job is not None:
                    self._fail(RuntimeError(f"the render process cannot be reached: {err}"))
                return
            if job is None or self.failed is not None:
                return

    def _receive_loop(self) -> None:
        while True:
            try:
                answer = self._conn.recv()
            except (EOFError, OSError) as err:
                if not self._closing:
                    self._fail(RuntimeError(f"the render process ended (exit status "
                                            f"{self._proc.poll()}): {err or 'no answer'}"))
                return
            if answer[0] == "error":
                self._fail(RuntimeError(answer[1]))
                return
            _, rgb, rendered = answer
            self.renders += int(rendered)
            deliver, self._deliver = self._deliver, None
            self._busy.clear()
            if deliver is None:
                continue
            try:
                deliver(rgb)
            except Exception as err:  # noqa: BLE001 -- a publishing error is not the mirror's
                self.log(f"render mirror: delivering a frame failed: {err}")


# ------------------------------------------------------------ the process
class _Mirror:
    """The child's side: its own SimWorld, the replayed log, the frames."""

    def __init__(self, spec: dict):
        from fastorient.sim.world import SimWorld
        self.world = SimWorld(renderer=spec["renderer"], width=spec["width"], height=spec["height"])
        cam = self.world.camera
        cam.near, cam.far, cam.projection_matrix = spec["near"], spec["far"], spec["projection"]
        self.tolerance = spec["tolerance"]
        self.last = None  # (snapshot vector, rgb) of the last render

    def replay(self, name, args, kwargs, result) -> None:
        got = getattr(self.world.bullet, name)(*args, **kwargs)
        if isinstance(result, int) and got != result:
            raise RuntimeError(f"replayed {name} gave id {got}, the world's gave {result}")

    def render(self, position, rotation, state):
        """(rgb, rendered): the frame of ``state``; the last one again when nothing moved."""
        flat = _flat(position, rotation, state)
        last = self.last
        if last is not None and last[0].shape == flat.shape and \
                float(np.max(np.abs(flat - last[0]))) <= self.tolerance:
            return last[1], False  # the renderer is deterministic
        b = self.world.bullet
        for body, pos, orn, joints in state:
            b.resetBasePositionAndOrientation(body, pos, orn)
            for j, q in enumerate(joints):
                b.resetJointState(body, j, q)
        rgb, _ = self.world.camera.render(position, rotation, segmentation=False)
        self.last = (flat, rgb)
        return rgb, True


def serve(conn: Connection) -> None:
    """The render process: build the mirror, then replay and render until told to stop."""
    try:
        mirror = _Mirror(conn.recv())
    except Exception as err:  # noqa: BLE001 -- told to the owner, who renders itself
        conn.send(("error", f"the mirror world could not be built: {type(err).__name__}: {err}"))
        return
    conn.send(("ready",))
    try:
        while True:
            try:
                job = conn.recv()
            except EOFError:  # the owner is gone
                return
            if job is None:
                return
            if job[0] == "call":
                mirror.replay(*job[1:])
            else:
                conn.send(("frame",) + mirror.render(*job[1:]))
    except Exception as err:  # noqa: BLE001
        try:
            conn.send(("error", f"{type(err).__name__}: {err}"))
        except OSError:
            pass
    finally:
        mirror.world.close()


__all__ = ["RenderMirror", "SceneLoggingClient", "SCENE_CALLS", "scene_state", "serve"]

if __name__ == "__main__":
    # roslaunch's Ctrl-C reaches the whole process group: the mirror ends with its owner's
    # connection (closed, or None sent), not before it.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    serve(Connection(int(sys.argv[1])))
