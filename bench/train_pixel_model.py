#!/usr/bin/env python3
"""Train the learned cue's pixel model on the tuning pool (``make pixel-model``; not a test).

Renders (or loads from ``--cache``) the tuning pool at seed 1, generates scenes and empty tables
of the unit tests' generator at seeds no test uses, samples object and table pixels, fits
one network per draw of pixels and writes their mean to ``src/fastorient/vision/pixel_model.npz``.
The held-out pool is never read. See :mod:`fastorient.eval.holdout.pixel_training`.

    python bench/train_pixel_model.py [--cache out/pixel_training] [--out PATH] [--workers 2]
"""
from __future__ import annotations

import argparse
import os
import sys
import time


def main(argv=None) -> int:
    from fastorient.eval.holdout import pixel_training as pt
    from fastorient.vision.pixels import MODEL_PATH, PixelEnsemble
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", default="out/pixel_training", help="folder of the rendered scenes")
    ap.add_argument("--out", default=MODEL_PATH)
    ap.add_argument("--n-per-class", type=int, default=pt.TRAINING_CASES_PER_CLASS)
    ap.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    args = ap.parse_args(argv)
    import numpy as np
    from fastorient import Params
    from fastorient.eval.holdout import load_cache
    from fastorient.eval.holdout.runner import render_cases
    from fastorient.eval.holdout.scenes import CLASSES
    classes = [c for c in CLASSES if c not in pt.LEFT_OUT]
    t0 = time.time()
    for _ in render_cases(classes, "tuning", args.n_per_class, pt.TRAINING_SEED, args.cache,
                          workers=args.workers):
        pass
    ids = {f"tuning-{c}-{pt.TRAINING_SEED}-{i:04d}" for c in classes for i in range(args.n_per_class)}
    border = Params().border_fraction
    members = []
    for seed in pt.DRAW_SEEDS:  # one network per draw of pixels; the model is their mean
        t0 = time.time()
        cases = (c for c in load_cache(args.cache) if c.meta["id"] in ids)
        x, y = pt.training_set(cases, border, seed=seed)
        xs, ys = pt.synthetic_set(border, seed=seed)
        print(f"draw {seed}: {len(y)} pixels ({y.mean():.1%} object) from the tuning pool, seed "
              f"{pt.TRAINING_SEED}, and {len(ys)} ({ys.mean():.1%} object) from "
              f"{pt.SYNTHETIC_SCENES} generated scenes, {pt.GRAY_PER_BACKGROUND} of gray objects "
              f"on {', '.join(pt.GRAY_BACKGROUNDS)} and {pt.EMPTY_PER_BACKGROUND} empty tables "
              f"per background, {time.time() - t0:.0f} s")
        x, y = np.concatenate([x, xs]), np.concatenate([y, ys])
        t0 = time.time()
        members.append(pt.train(x, y))
        print(f"  trained {pt.HIDDEN} in {time.time() - t0:.0f} s; training accuracy "
              f"{pt.accuracy(members[-1], x, y):.3f}")
    model = PixelEnsemble(members)
    model.save(args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
