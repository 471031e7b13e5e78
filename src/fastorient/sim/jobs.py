"""Work handed to the simulation thread: a mixin of :class:`~fastorient.sim.runner.SimRunner`. No ROS.

- **One owner.** PyBullet is not shared between threads. The runner's
  :meth:`~fastorient.sim.runner.SimRunner.run` loop is the simulation thread; every other thread hands work to it with :meth:`SimJobs.call`
  (run a function there and wait for its result or error) or :meth:`SimJobs.post` (do not
  wait). Before ``run()`` starts, and when it is never started (tests, scripts), ``call`` runs
  the function at once on the calling thread; :meth:`SimJobs.claim` makes a thread the
  simulation thread early, so that other threads' calls queue for it from then on.
- **Draining.** The runner drains the queue with ``_run_jobs`` between physics steps, and --
  only jobs marked ``in_motion_ok`` -- between the steps of a blocking motion; the others wait
  for the motion's end. When the loop ends, every queued job fails (``_fail_pending``).
- **Interrupts.** ``_interrupted(fn)`` ends a running blocking motion (it raises
  :class:`~fastorient.sim.scene_services.Stopped` at its next step) and then runs ``fn``.

The state lives in SimRunner's ``__init__``: ``_jobs`` (the queue), ``_cond`` (woken on every
new job), ``_owner`` (the simulation thread's id, or None), ``_closed``, ``_interrupt``,
``call_timeout``, ``log`` and ``should_stop()``.
"""
from __future__ import annotations

import queue
import threading
from typing import Optional

from fastorient.sim.scene_services import Stopped


class _Job:
    def __init__(self, fn, in_motion_ok=False, waited=True):
        self.fn = fn
        self.in_motion_ok = in_motion_ok
        self.waited = waited
        self.done = threading.Event()
        self.result = None
        self.error = None


class SimJobs:
    """claim, call, post and the queue the simulation loop drains (needs SimRunner's state)."""

    def claim(self) -> None:
        """Make the calling thread the simulation thread now, before :meth:`run` (which it must
        call later): from here on other threads' calls queue and wait for run()."""
        self._owner = threading.get_ident()

    def _run_jobs(self, in_motion: bool) -> None:
        deferred = []
        while True:
            try:
                job = self._jobs.get_nowait()
            except queue.Empty:
                break
            if in_motion and not job.in_motion_ok:
                deferred.append(job)
                continue
            try:
                job.result = job.fn()
            except Stopped as err:  # a job that stepped the world inside a stopped motion
                job.error = RuntimeError("stopped")
                job.done.set()
                raise err
            except Exception as err:  # reported to the caller; the simulation keeps running
                job.error = err
                if not job.waited:
                    self.log(f"sim runner: {err}")
            job.done.set()
        for job in deferred:
            self._jobs.put(job)

    def _fail_pending(self, err) -> None:
        while True:
            try:
                job = self._jobs.get_nowait()
            except queue.Empty:
                return
            job.error = err
            job.done.set()

    def _running_elsewhere(self) -> bool:
        return self._owner is not None and self._owner != threading.get_ident()

    def call(self, fn, in_motion_ok: bool = False, timeout: Optional[float] = None):
        """Run ``fn()`` on the simulation thread and return its result (or raise its error).

        Args:
            fn: the work; it may use the world and the driver.
            in_motion_ok: may run between the steps of a blocking motion (else it waits for
                the motion's end).
            timeout: [s, wall] default ``call_timeout``.

        Raises:
            TimeoutError: the simulation thread did not answer in time.
            RuntimeError: the simulation has stopped.
        """
        if self._closed:
            raise RuntimeError("the simulation has stopped")
        if not self._running_elsewhere():
            return fn()
        if self.should_stop():
            raise RuntimeError("the simulation is shutting down")
        job = _Job(fn, in_motion_ok)
        self._jobs.put(job)
        with self._cond:
            self._cond.notify_all()
        if not job.done.wait(self.call_timeout if timeout is None else timeout):
            raise TimeoutError("the simulation thread did not answer in time")
        if job.error is not None:
            raise job.error
        return job.result

    def post(self, fn, in_motion_ok: bool = False) -> None:
        """Queue ``fn()`` for the simulation thread without waiting (errors go to ``log``)."""
        if not self._running_elsewhere():
            try:
                fn()
            except Exception as err:
                self.log(f"sim runner: {err}")
            return
        self._jobs.put(_Job(fn, in_motion_ok, waited=False))
        with self._cond:
            self._cond.notify_all()

    def _interrupted(self, fn):
        """``fn`` on the simulation thread after ending a running blocking motion."""
        self._interrupt.set()
        try:
            return self.call(lambda: (self._interrupt.clear(), fn())[1])
        finally:
            self._interrupt.clear()


__all__ = ["SimJobs"]
