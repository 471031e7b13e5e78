"""Run evaluation chunks in this process, in worker processes, or as Ray tasks; record them.

A task is a :class:`~fastorient.eval.main_eval.MainChunk` or a
:class:`~fastorient.eval.grasp_test.GraspChunk`. Each process keeps one simulator world
(:class:`~fastorient.sim.hand_scene.HandWorld`, which also runs grasps) and one FastOrient per
mode; a chunk's records depend only on the chunk (names, repetition numbers and the seeds drawn
from them), so one worker, N workers and a Ray cluster write the same records, in another order
(only ``wall_time_s`` differs). Only this process writes ``trials.jsonl``
(:class:`~fastorient.eval.store.TrialStore`), a chunk at a time as it comes back; tasks whose
trials are all there already are skipped.

Workers are spawned (a forked one would share this process's renderer state), each making its
own world, with one BLAS thread each (``OPENBLAS_NUM_THREADS=1`` and friends,
set before numpy is imported by ``fastorient-evaluate``): the arm bridge's small solves were
100x slower with BLAS threads fighting the renderer's.
"""
from __future__ import annotations

import os
import signal
import sys
from contextlib import contextmanager
from typing import Callable, Optional, Sequence

SINGLE_THREAD_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
_STATE: dict = {}


def single_thread_env() -> None:
    """Set the BLAS thread variables (before numpy is imported, for this process's children)."""
    for key, value in SINGLE_THREAD_ENV.items():
        os.environ.setdefault(key, value)


def run_task(task) -> list[dict]:
    """Run one chunk in this process's world (made on first use) and return its records."""
    from fastorient.eval.grasp_test import GraspChunk, run_grasp_chunk
    from fastorient.eval.main_eval import make_detectors, run_main_chunk
    if "world" not in _STATE:
        from fastorient.sim.hand_scene import HandWorld
        _STATE["world"] = HandWorld()
        _STATE["detectors"] = make_detectors()
    world, detectors = _STATE["world"], _STATE["detectors"]
    if isinstance(task, GraspChunk):
        return run_grasp_chunk(world, task, detectors)
    return run_main_chunk(world, task, detectors)


@contextmanager
def _package_first_on_path():
    """While workers are spawned: the folder this process imported ``fastorient`` from first on
    sys.path (which the children copy). catkin's devel-space relay puts the source tree at the
    front of sys.path; a child importing ``fastorient`` from there would miss the compiled
    modules of the devel space (the ViSP binding)."""
    import fastorient
    home = os.path.dirname(os.path.dirname(os.path.abspath(fastorient.__file__)))
    saved = list(sys.path)
    sys.path[:] = [home] + [p for p in saved if os.path.abspath(p or ".") != home]
    try:
        yield
    finally:
        sys.path[:] = saved


def close_world() -> None:
    """Close this process's world (if any)."""
    world = _STATE.pop("world", None)
    _STATE.pop("detectors", None)
    if world is not None:
        world.close()


def pending(tasks: Sequence, done: set) -> list:
    """The tasks with at least one trial not in ``done``."""
    return [t for t in tasks if not all(tid in done for tid in t.trial_ids())]


def _order(task) -> tuple:
    """Main evaluation first, then the paper's method, then the full pipeline (its figures come
    first); within each, the longest chunks first (better balance). Results do not depend on it."""
    variant = getattr(task, "variant", "")
    rank = {"": 0, "paper_method": 1, "full_pipeline": 2}.get(variant, 3)
    return (rank, -len(task.trial_ids()))


def _terminate_on_sigterm() -> None:
    def handler(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")
    signal.signal(signal.SIGTERM, handler)


def run_tasks(tasks: Sequence, store, workers: int = 1, ray_address: Optional[str] = None,
              progress: bool = True, description: str = "trials",
              on_chunk: Optional[Callable[[list], None]] = None) -> int:
    """Run the tasks not yet in ``store`` and append their records; return the trials written.

    Args:
        tasks: chunks (see the module docstring).
        store: a :class:`~fastorient.eval.store.TrialStore`.
        workers: processes (1: in this process).
        ray_address: run as Ray tasks on this cluster (``"local"``: Ray's local mode, in this
            process, for tests) instead of processes.
        progress: show a tqdm bar (trials, with an ETA).
        on_chunk: called with each chunk's records after they are written.
    """
    from tqdm import tqdm
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    single_thread_env()
    todo = sorted(pending(tasks, store.done), key=_order)
    total = sum(len(t.trial_ids()) for t in tasks)
    bar = tqdm(total=total, initial=total - sum(len(t.trial_ids()) for t in todo), unit="trial",
               desc=description, disable=not progress, dynamic_ncols=True, smoothing=0.05)
    written = 0

    def record(records):
        nonlocal written
        n = store.append(records)
        written += n
        bar.update(len(records))
        if on_chunk is not None:
            on_chunk(records)

    try:
        if not todo:
            return 0
        if ray_address:
            _run_ray(todo, ray_address, record)
        elif workers == 1:
            for task in todo:
                record(run_task(task))
        else:
            import multiprocessing as mp
            _terminate_on_sigterm()
            ctx = mp.get_context("spawn")
            with _package_first_on_path():
                pool = ctx.Pool(min(workers, len(todo)))
            with pool:
                try:
                    for records in pool.imap_unordered(run_task, todo, chunksize=1):
                        record(records)
                except BaseException:
                    pool.terminate()
                    raise
    finally:
        bar.close()
    return written


def _run_ray(todo, address: str, record) -> None:
    try:
        import ray
    except ImportError as err:
        raise SystemExit("--ray needs Ray: pip install 'ray==2.40.0' (see the README)") from err
    env = {"env_vars": dict(SINGLE_THREAD_ENV)}
    if address == "local":
        ray.init(local_mode=True, include_dashboard=False, log_to_driver=False,
                 ignore_reinit_error=True)
    else:
        ray.init(address=address, runtime_env=env, ignore_reinit_error=True)
    try:
        remote = ray.remote(num_cpus=1)(run_task)
        waiting = [remote.remote(t) for t in todo]
        while waiting:
            done, waiting = ray.wait(waiting, num_returns=1)
            for ref in done:
                record(ray.get(ref))
    finally:
        ray.shutdown()


__all__ = ["run_tasks", "run_task", "pending", "close_world", "single_thread_env", "SINGLE_THREAD_ENV"]
