"""SimRunner: one thread that owns a SimWorld and its SimDriver, paced or in lock-step. No ROS.

sim_node (fastorient.ros.sim_node) is a thin ROS face on this: it converts messages and calls
the runner; everything about time and threads is here, where it is tested without a master.
This module holds the loop, the pacing, the lock-step grants, the hooks and the robot's
commands; its two mixins hold the rest: :mod:`fastorient.sim.jobs` (how other threads hand work
to the simulation thread) and :mod:`fastorient.sim.scene_services` (the evaluation's operations).

- **One owner.** PyBullet is not shared between threads. :meth:`run` is the simulation loop;
  every other thread hands work to it with :meth:`call` or :meth:`post`
  (:class:`~fastorient.sim.jobs.SimJobs`, whose module says when a job runs).
- **Physics and drivers.** Each pass of the loop advances one physics step
  (:data:`~fastorient.sim.physics.TIME_STEP`); after every physics step -- also inside the
  world's own blocking motions -- the :class:`~fastorient.sim.driver.SimDriver` ends stale
  velocity commands and finished gripper goals (``driver.after_step``), then the hooks run.
- **Pacing.** ``real_time_factor`` 1 keeps simulated time with the wall clock (2 = twice as
  fast, 0 = as fast as it goes); rendering a frame takes tens of ms, after which the physics
  catches up, so simulated and wall time agree on average. Real time comes first: while the
  physics is more than one camera period behind the clock (a slow render on a loaded machine),
  a due frame waits, so the camera rate drops instead of the simulation slowing down; more than
  0.5 s behind, the runner does not race to catch up.
- **Lock-step.** With ``lockstep`` the physics advances only by steps granted with :meth:`step`
  (which waits until they are done); a blocking motion (:meth:`reach`) needs steps granted from
  another thread while it runs.
- **Hooks** (set by the owner; run on the simulation thread): ``on_step()`` after every physics
  step (e.g. /clock), ``on_state()`` at ``state_rate`` (joint states, tf), ``on_camera()`` at
  ``camera_rate`` while ``camera_wanted()`` (someone listens); all in simulated time.
  ``on_camera`` gets its image with :meth:`render_frame`.
- **Render process.** With ``render_thread`` (real time only; lock-step and the GUI render on the
  simulation thread) :meth:`render_frame` has the frame rendered by a
  :class:`~fastorient.sim.render_mirror.RenderMirror` on a second client in a process of its own, so
  that a slow frame (180-240 ms on Debian 13's Mesa) does not hold up the physics and the state
  hooks; while a frame is being rendered, a due one waits for the next physics step. Should the mirror fail, frames are
  rendered on the simulation thread again.
- **Evaluation only** (:mod:`fastorient.sim.scene_services`): :meth:`reset_scene`,
  :meth:`ground_truth`, :meth:`hide_object`, :meth:`reach` (the evaluation's scripted approach),
  :meth:`stop`. A stop or a reset ends a running blocking motion first.

API::

    runner = SimRunner(renderer="tiny", real_time_factor=1.0, lockstep=False)
    runner.reset_scene("banana", "beige", "top", yaw=None, seed=0)  # -> SceneSpec
    runner.on_state = publish_joint_states                        # hooks, then
    threading.Thread(target=runner.run).start()                   # the simulation thread
    runner.command_velocity(qd6)          # ValueError at once for a bad command (arm holds)
    gid = runner.gripper_goal(0.0, 40.0)  # -> goal id; runner.gripper_state() -> GripperState
    runner.gripper_cancel(gid)
    runner.shutdown()
"""
from __future__ import annotations

import logging
import math
import queue
import threading
import time
from typing import Callable, Optional

import numpy as np

from fastorient.sim.driver import SimDriver
from fastorient.sim.jobs import SimJobs
from fastorient.sim.scene_services import SceneServices, Stopped
from fastorient.sim.physics import PHYSICS_RATE, TIME_STEP

LOG = logging.getLogger(__name__)
#: The most physics steps one :meth:`SimRunner.step` call grants (100 simulated seconds).
MAX_GRANT = int(100 * PHYSICS_RATE)


def _make_world(runner, **kwargs):
    """A SimWorld whose every physics step goes through ``runner._after_step``."""
    from fastorient.sim.world import SimWorld

    class _RunnerWorld(SimWorld):
        def step(self, n=1):
            for _ in range(int(n)):
                SimWorld.step(self, 1)
                runner._after_step()

    return _RunnerWorld(**kwargs)


class SimRunner(SimJobs, SceneServices):
    """The simulation thread's state: world, driver, job queue, pacing, lock-step budget.

    Args:
        gui, renderer: for the SimWorld ("auto" | "tiny" | "egl").
        real_time_factor: simulated seconds per wall second (0 = as fast as possible).
        lockstep: physics only through :meth:`step`.
        camera_rate: [Hz, simulated] ``on_camera`` calls.
        state_rate: [Hz, simulated] ``on_state`` calls.
        call_timeout: [s, wall] how long :meth:`call` waits for the simulation thread.
        clock_epoch: simulated clock at the start (s); None: the wall time now, or 1.0 in
            lock-step (a clock that starts near zero, as /use_sim_time expects).
        driver_options: keyword arguments of :class:`SimDriver` (command_timeout, ...).
        render_thread: render wrist frames in a process of their own (see the module docstring;
            ignored in lock-step and with the GUI).
        should_stop: ``f() -> bool``, polled by the loops (e.g. rospy.is_shutdown).
        log: ``f(message)`` for warnings from the simulation thread (default: logging).

    Raises:
        ValueError: a bad rate or option.
    """

    def __init__(self, gui: bool = False, renderer: str = "auto", real_time_factor: float = 1.0,
                 lockstep: bool = False, camera_rate: float = 15.0, state_rate: float = 50.0,
                 call_timeout: float = 60.0, clock_epoch: Optional[float] = None,
                 driver_options: Optional[dict] = None, render_thread: bool = False,
                 should_stop: Optional[Callable[[], bool]] = None,
                 log: Optional[Callable[[str], None]] = None):
        for name, value in (("camera_rate", camera_rate), ("state_rate", state_rate),
                            ("call_timeout", call_timeout)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        if not (math.isfinite(real_time_factor) and real_time_factor >= 0):
            raise ValueError(f"real_time_factor must be a finite number >= 0, got {real_time_factor!r}")
        self.real_time_factor = float(real_time_factor)
        self.lockstep = bool(lockstep)
        self.camera_rate = float(camera_rate)
        self.state_rate = float(state_rate)
        self.call_timeout = float(call_timeout)
        self._external_stop = should_stop or (lambda: False)
        self._shutdown = threading.Event()
        self.log = log or LOG.warning
        self.on_step: Optional[Callable[[], None]] = None
        self.on_state: Optional[Callable[[], None]] = None
        self.on_camera: Optional[Callable[[], None]] = None
        self.camera_wanted: Callable[[], bool] = lambda: True

        self._jobs: queue.Queue = queue.Queue()
        self._cond = threading.Condition()
        self._budget = 0              # lock-step: physics steps granted and not yet done
        self._interrupt = threading.Event()
        self._in_motion = False       # a blocking motion (reach) is running
        self._quiet = False           # True: no hooks, pacing or jobs (scene set-up)
        self._owner: Optional[int] = None  # the simulation thread, once run() has started
        self._closed = False          # run() has ended (the world is closed)
        self._clock_steps = 0
        self.clock_epoch = float(clock_epoch) if clock_epoch is not None else (
            1.0 if self.lockstep else time.time())
        self._wall0 = time.monotonic()
        self._next_cam = 0.0
        self._next_state = 0.0
        self.frames = 0
        self.world = _make_world(self, gui=bool(gui), renderer=str(renderer))
        self.driver = SimDriver(self.world, **(driver_options or {}))
        self.mirror = None
        if render_thread and not self.lockstep and not gui:
            from fastorient.sim.render_mirror import RenderMirror
            self.mirror = RenderMirror(self.world, log=self.log)  # before the first scene

    # ------------------------------------------------------------------ time
    @property
    def sim_time(self) -> float:
        """Simulated seconds since the last scene reset."""
        return self.world.sim_time

    @property
    def clock(self) -> float:
        """The simulated clock (s): ``clock_epoch`` plus every physics step since the start."""
        return self.clock_epoch + self._clock_steps * TIME_STEP

    @property
    def in_motion(self) -> bool:
        """A blocking motion (:meth:`reach`) is running."""
        return self._in_motion

    def should_stop(self) -> bool:
        return self._shutdown.is_set() or bool(self._external_stop())

    def shutdown(self) -> None:
        """End :meth:`run` (and a running motion) soon; run() closes the world."""
        self._shutdown.set()
        self._interrupt.set()
        with self._cond:
            self._cond.notify_all()

    def _after_step(self) -> None:
        """After every physics step, also inside the world's own motions."""
        self._clock_steps += 1
        if self._quiet:
            return
        self.driver.after_step()
        if self.on_step is not None:
            self.on_step()
        self._publish_due()
        if self._in_motion:
            self._run_jobs(in_motion=True)
            if self._interrupt.is_set():
                raise Stopped()
        self._pace()

    def _pace(self) -> None:
        if self.lockstep:
            with self._cond:
                self._budget -= 1
                if self._budget <= 0:
                    self._cond.notify_all()
                # Inside a motion wait here for more steps; between them the main loop waits,
                # so that resets and other jobs can run.
                while self._in_motion and self._budget <= 0 and not self.should_stop():
                    if self._interrupt.is_set():
                        raise Stopped()  # before the motion takes an ungranted step
                    self._cond.wait(0.05)
                    self._run_jobs(in_motion=True)
            return
        rtf = self.real_time_factor
        if rtf <= 0:
            return
        delay = self._wall0 + self._clock_steps * TIME_STEP / rtf - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        elif delay < -0.5:  # far behind (a slow render under load): do not race to catch up
            self._wall0 -= delay

    def lag(self) -> float:
        """How far (s) the physics is behind the wall clock in real-time mode (0 otherwise)."""
        rtf = self.real_time_factor
        if self.lockstep or rtf <= 0 or self._quiet:
            return 0.0
        return time.monotonic() - (self._wall0 + self._clock_steps * TIME_STEP / rtf)

    def _publish_due(self) -> None:
        t = self.world.sim_time
        if t + 1e-9 >= self._next_state or t < self._next_state - 1.0:
            self._next_state = t + 1.0 / self.state_rate
            if self.on_state is not None:
                self.on_state()
        if self.on_camera is not None and (t + 1e-9 >= self._next_cam or t < self._next_cam - 1.0):
            if self.lag() > 1.0 / self.camera_rate:
                return  # real time first: a frame waits until the physics has caught up
            # False: no frame made (the render process is busy); it is due again at the next step
            if self.camera_wanted() and self.on_camera() is not False:
                self._next_cam = t + 1.0 / self.camera_rate
                self.frames += 1

    # ------------------------------------------------------------- the loop
    def run(self) -> None:
        """The simulation thread: jobs and physics until :meth:`shutdown` or ``should_stop``."""
        if self._owner is not None and self._owner != threading.get_ident():
            raise RuntimeError("run() must be called from the thread that claimed the simulation")
        self._owner = threading.get_ident()
        self._wall0 = time.monotonic() - self._clock_steps * TIME_STEP / max(self.real_time_factor, 1e-9)
        try:
            while not self.should_stop():
                self._run_jobs(in_motion=False)
                if self.lockstep:
                    with self._cond:
                        if self._budget <= 0:
                            self._cond.wait(0.05)
                            continue
                self.world.step(1)
        finally:
            self._closed = True
            self._fail_pending(RuntimeError("the simulation has stopped"))
            if self.mirror is not None:
                self.mirror.close()
            self.world.close()

    def render_frame(self, deliver: Callable[[np.ndarray], None]) -> bool:
        """The wrist image of the scene now, handed to ``deliver(rgb)`` (HxWx3 uint8).

        On the simulation thread: at once, or -- with the render process -- later, from a thread
        of the mirror's. Returns False when no frame was made (the process is busy with the last one).
        """
        if self.mirror is not None and self.mirror.failed is None:
            return self.mirror.request(deliver)
        deliver(self.world.camera_rgb())
        return True

    # ----------------------------------------------------------- the robot
    def command_velocity(self, qd) -> None:
        """Have the driver follow joint velocities ``qd`` (rad/s, 6) from now on.

        Raises:
            ValueError: a bad command (checked here, at once); the arm is told to hold still.
        """
        try:
            arr = self.driver.check_velocity(qd)
        except ValueError:
            self.post(self.driver.hold, in_motion_ok=False)
            raise

        def apply():
            if self._in_motion:
                if np.any(arr):  # the bridge's idle zeros are no news
                    self.log("sim runner: velocity command ignored: a scripted motion is running")
                return
            self.driver.command_velocity(arr)
        self.post(apply, in_motion_ok=True)

    def hold(self) -> None:
        """Stop following a velocity command: the arm holds still (waits for the thread)."""
        self.call(self.driver.hold)

    def gripper_goal(self, position: float, max_effort: float = 0.0) -> int:
        """Start a gripper goal (see :meth:`SimDriver.gripper_goal`); returns its id."""
        return self.call(lambda: self.driver.gripper_goal(position, max_effort), in_motion_ok=True)

    def gripper_state(self):
        """The driver's :class:`~fastorient.sim.driver.GripperState` now."""
        return self.call(self.driver.gripper_state, in_motion_ok=True)

    def gripper_cancel(self, goal_id: Optional[int] = None) -> None:
        """Cancel the running gripper goal (only if it is ``goal_id``, when given)."""
        def cancel():
            if goal_id is None or self.driver.gripper_state().goal_id == goal_id:
                self.driver.gripper_cancel()
        self.call(cancel, in_motion_ok=True)

    def step(self, n: int, timeout: Optional[float] = None) -> bool:
        """Lock-step: grant ``n`` physics steps and wait until they are done (True) or timeout.

        Raises:
            ValueError: not in lock-step, or ``n`` outside 1 .. MAX_GRANT.
        """
        if not self.lockstep:
            raise ValueError("not in lock-step mode (~lockstep false)")
        n = int(n)
        if not 1 <= n <= MAX_GRANT:
            raise ValueError(f"steps must be in 1..{MAX_GRANT}, got {n}")
        if not self._running_elsewhere():  # no simulation thread: do them here
            with self._cond:
                self._budget += n
            self.world.step(n)
            return True
        deadline = time.monotonic() + (self.call_timeout if timeout is None else timeout)
        with self._cond:
            self._budget += n
            self._cond.notify_all()
            while self._budget > 0 and time.monotonic() < deadline and not self.should_stop():
                self._cond.wait(0.05)
            return self._budget <= 0


__all__ = ["SimRunner", "Stopped", "MAX_GRANT"]
