"""RenderMirror: the wrist camera rendered on a second PyBullet client, in a thread of its own. No ROS.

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
- **The mirror.** :class:`RenderMirror` owns a second :class:`~fastorient.sim.world.SimWorld`
  (built on its own thread, so that its EGL context lives there), whose construction makes the
  same calls as the first one's. Its thread replays the log in order, so every body, shape and
  texture gets the same id on both clients (checked: a different id stops the mirror).
- **A frame.** :meth:`RenderMirror.request`, on the simulation thread, takes a snapshot (every
  body's base pose and joint positions, and the camera pose) and queues it behind the log; the
  mirror sets its bodies to it, renders with the world's own camera settings and hands the image
  to ``deliver``. PyBullet releases the GIL while it renders, so the simulation thread goes on.
  One frame at a time: while one is being rendered, ``request`` returns False and the camera rate
  drops, as it does on the simulation thread.
- **A safe state.** If the mirror cannot be built or fails (a renderer error, a replay out of
  step), it stops, says why once through ``log`` and :attr:`RenderMirror.failed` is set; the
  owner (:class:`~fastorient.sim.runner.SimRunner`) then renders on the simulation thread again.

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
import threading
from typing import Callable, Optional

import numpy as np

from fastorient.sim.bullet import BulletClient

LOG = logging.getLogger(__name__)

#: The PyBullet calls that build or change what a camera sees, replayed on the mirror.
SCENE_CALLS = frozenset({
    "loadURDF", "loadSDF", "loadMJCF", "loadTexture", "createCollisionShape",
    "createCollisionShapeArray", "createVisualShape", "createVisualShapeArray", "createMultiBody",
    "changeVisualShape", "removeBody", "removeCollisionShape", "removeVisualShape",
    "resetSimulation"})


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
    """Every body's (id, base position, base orientation, joint positions): what a render shows."""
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
    """The wrist camera of ``world`` rendered on a second client in a thread (module docstring).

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
        self.renders = 0              # images actually rendered (a reused one is not)
        self._jobs: queue.SimpleQueue = queue.SimpleQueue()
        self._busy = threading.Event()
        self._ready = threading.Event()
        self._last = None             # (snapshot vector, rgb) of the last render
        self._mirror = None
        world.bullet.scene_sink = self._record
        self._thread = threading.Thread(target=self._run, name="render_mirror", daemon=True)
        self._thread.start()
        if not self._ready.wait(build_timeout):
            self._fail(TimeoutError(f"the mirror world was not built in {build_timeout:g} s"))

    @property
    def busy(self) -> bool:
        """A frame is being rendered."""
        return self._busy.is_set()

    def _record(self, name, args, kwargs, result) -> None:
        if self.failed is None:
            self._jobs.put(("call", name, args, kwargs, result))

    def request(self, deliver: Callable[[np.ndarray], None]) -> bool:
        """Snapshot the scene now (on the simulation thread) and have it rendered.

        ``deliver(rgb)`` (HxWx3 uint8) runs on the mirror's thread once the image is ready.
        Returns False (nothing queued) while a frame is being rendered or once the mirror failed.
        """
        if self.failed is not None or self._busy.is_set():
            return False
        pose = self.world.camera_pose()
        state = scene_state(self.world.bullet)
        self._busy.set()
        self._jobs.put(("render", pose.position, pose.rotation, state, deliver))
        return True

    def close(self, timeout: float = 5.0) -> None:
        """Stop the thread (after the job in hand) and close the mirror's world."""
        if self.world.bullet is not None:
            self.world.bullet.scene_sink = None
        self._jobs.put(None)
        self._thread.join(timeout)

    # ------------------------------------------------------- mirror thread
    def _fail(self, err: BaseException) -> None:
        if self.failed is None:
            self.failed = err
            self._busy.clear()
            self.log(f"render mirror stopped ({type(err).__name__}: {err}); "
                     "the wrist camera renders on the simulation thread from now on")

    def _run(self) -> None:
        from fastorient.sim.world import SimWorld
        main = self.world
        try:
            camera = main.camera
            self._mirror = SimWorld(renderer=main.renderer, width=camera.width, height=camera.height)
            mine = self._mirror.camera
            mine.near, mine.far, mine.projection_matrix = camera.near, camera.far, camera.projection_matrix
        except Exception as err:  # noqa: BLE001 -- any failure: the owner renders itself
            self._fail(err)
            return
        finally:
            self._ready.set()
        try:
            while True:
                job = self._jobs.get()
                if job is None or self.failed is not None:
                    break
                if job[0] == "call":
                    self._replay(*job[1:])
                else:
                    self._render(*job[1:])
        except Exception as err:  # noqa: BLE001
            self._fail(err)
        finally:
            self._mirror.close()

    def _replay(self, name, args, kwargs, result) -> None:
        got = getattr(self._mirror.bullet, name)(*args, **kwargs)
        if isinstance(result, int) and got != result:
            raise RuntimeError(f"replayed {name} gave id {got}, the world's gave {result}")

    def _render(self, position, rotation, state, deliver) -> None:
        flat = _flat(position, rotation, state)
        last = self._last
        if last is not None and last[0].shape == flat.shape and \
                float(np.max(np.abs(flat - last[0]))) <= self.world.render_tolerance:
            rgb = last[1]  # nothing moved: the renderer is deterministic
        else:
            b = self._mirror.bullet
            for body, pos, orn, joints in state:
                b.resetBasePositionAndOrientation(body, pos, orn)
                for j, q in enumerate(joints):
                    b.resetJointState(body, j, q)
            rgb, _ = self._mirror.camera.render(position, rotation, segmentation=False)
            self._last = (flat, rgb)
            self.renders += 1
        self._busy.clear()
        try:
            deliver(rgb.copy())
        except Exception as err:  # noqa: BLE001 -- a publishing error is not the mirror's
            self.log(f"render mirror: delivering a frame failed: {err}")


__all__ = ["RenderMirror", "SceneLoggingClient", "SCENE_CALLS", "scene_state"]
