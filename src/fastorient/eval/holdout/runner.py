"""Render (or load) cases and detect in them, in this process or in worker processes.

Each worker keeps one :class:`~fastorient.eval.holdout.render.Renderer` (one BulletClient) and
one FastOrient per mode; a task is (class, pool, seed, index) and its result depends only on
it, so one worker and N workers give the same rows. Only the parent writes the cache index.
"""
from __future__ import annotations

import multiprocessing as mp
import os
from typing import Iterable, Optional

_STATE: dict = {}
MODES = ("improved", "paper")


def _detectors(modes):
    if "detectors" not in _STATE:
        from fastorient import FastOrient, Params
        _STATE["detectors"] = {m: FastOrient(Params(mode=m)) for m in MODES}
    return {m: _STATE["detectors"][m] for m in modes}


def detect_case(case, modes) -> dict:
    """Score ``case`` in each mode: {mode: score row} (see :func:`score.score_detection`)."""
    from fastorient.eval.holdout.score import score_detection
    out = {}
    for mode, fo in _detectors(modes).items():
        det = fo.detect(case.rgb)
        row = score_detection(det, case.target, case.other, case.meta["truth"])
        row["mask"] = det.mask if det.found else None
        row["centroid"] = list(det.centroid) if det.found else None
        row["major_axis"] = float(det.major_axis) if det.found else None
        out[mode] = row
    return out


def _render_task(task):
    from fastorient.eval.holdout.cache import save_case
    from fastorient.eval.holdout.render import Renderer
    from fastorient.eval.holdout.scenes import make_scene
    cls, pool, seed, index, cache, modes = task
    if "renderer" not in _STATE:
        _STATE["renderer"] = Renderer()
    case = _STATE["renderer"].render(make_scene(cls, pool, seed, index))
    meta = save_case(cache, case) if cache else dict(case.meta)
    rows = detect_case(case, modes) if modes else {}
    for row in rows.values():  # masks stay in the worker: the gallery re-detects its few cases
        row.pop("mask", None)
    return meta, rows


def _load_task(task):
    from fastorient.eval.holdout.cache import load_case
    root, meta, modes = task
    case = load_case(root, meta)
    rows = detect_case(case, modes)
    for row in rows.values():
        row.pop("mask", None)
    return meta, rows


def _init_worker():
    for key in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(key, "1")
    import cv2
    cv2.setNumThreads(1)


def _map(fn, tasks: list, workers: int, progress=None):
    if workers <= 1:
        for t in tasks:
            res = fn(t)
            if progress:
                progress(res)
            yield res
        return
    from fastorient.eval.parallel import _package_first_on_path
    ctx = mp.get_context("spawn")
    with _package_first_on_path():
        pool = ctx.Pool(workers, initializer=_init_worker)
    try:
        for res in pool.imap(fn, tasks, chunksize=2):
            if progress:
                progress(res)
            yield res
    finally:
        pool.close()
        pool.join()


def render_cases(classes: Iterable[str], pool: str, n_per_class: int, seed: int,
                 cache: Optional[str], modes=(), workers: int = 1, progress=None):
    """Yield (meta, {mode: row}) for every case; cases already in ``cache`` are loaded instead
    of rendered (and detected again)."""
    from fastorient.eval.holdout.cache import append_index, cached_ids
    done = cached_ids(cache) if cache else set()
    tasks, have = [], []
    for cls in classes:
        for i in range(n_per_class):
            case_id = f"{pool}-{cls}-{seed}-{i:04d}"
            if case_id in done:
                have.append(case_id)
            else:
                tasks.append((cls, pool, seed, i, cache, tuple(modes)))
    if have:
        import json
        from pathlib import Path
        metas = {}
        for line in open(Path(cache) / "cases.jsonl"):
            if line.strip():
                m = json.loads(line)
                metas[m["id"]] = m
        load = [(cache, metas[k], tuple(modes)) for k in have]
        if modes:
            yield from _map(_load_task, load, workers, progress)
        else:
            for t in load:
                yield t[1], {}
    batch = []
    for meta, rows in _map(_render_task, tasks, workers, progress):
        if cache:
            batch.append(meta)
            if len(batch) >= 20:
                append_index(cache, batch)
                batch = []
        yield meta, rows
    if cache and batch:
        append_index(cache, batch)
