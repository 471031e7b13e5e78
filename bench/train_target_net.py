#!/usr/bin/env python3
"""Train the learned target's network on the tuning pool (``make target-net``; not a test).

Renders (or loads from ``--cache``) the tuning pool at the seeds of
:data:`fastorient.eval.holdout.net_training.TRAINING_SEEDS` (or ``--seeds``), adds the unit
tests' generated scenes and empty tables, trains the U-Net with PyTorch and writes it as ONNX to
``src/fastorient/vision/target_net.onnx``. The held-out pool is never read. Needs PyTorch and
onnx (``pip install -e .[train]``); the detector itself needs neither.

    python bench/train_target_net.py [--cache out/net_training] [--out PATH] [--workers 2]
                                     [--seeds 1 2] [--epochs 14]

A variant written with ``--out`` is measured on the pools with ``bench/holdout.py --target-net``.
"""
from __future__ import annotations

import argparse
import os
import sys
import time


def main(argv=None) -> int:
    from fastorient.eval.holdout import net_training as nt
    from fastorient.vision.target_net import MODEL_PATH
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", default="out/net_training", help="folder of the rendered scenes")
    ap.add_argument("--out", default=MODEL_PATH)
    ap.add_argument("--seeds", type=int, nargs="+", default=list(nt.TRAINING_SEEDS),
                    help="the tuning pool's seeds to train on (never 0, which the results are "
                         "reported on)")
    ap.add_argument("--n-per-class", type=int, default=nt.CASES_PER_CLASS)
    ap.add_argument("--epochs", type=int, default=nt.EPOCHS)
    ap.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    args = ap.parse_args(argv)
    if 0 in args.seeds:
        ap.error("--seeds: seed 0 is the tuning pool's report seed; train on others")
    import numpy as np
    import torch
    from fastorient import Params
    from fastorient.eval.holdout import load_cache
    from fastorient.eval.holdout.pixel_training import synthetic_frames
    from fastorient.eval.holdout.runner import render_cases
    from fastorient.eval.holdout.scenes import CLASSES
    torch.set_num_threads(args.workers)
    classes = [c for c in CLASSES if c not in nt.LEFT_OUT]
    border = Params().border_fraction
    xs, ys = [], []
    for seed in args.seeds:
        t0 = time.time()
        folder = os.path.join(args.cache, f"seed{seed}")
        for _ in render_cases(classes, "tuning", args.n_per_class, seed, folder, workers=args.workers):
            pass
        ids = {f"tuning-{c}-{seed}-{i:04d}" for c in classes for i in range(args.n_per_class)}
        frames = ((c.rgb, c.target, c.other) for c in load_cache(folder) if c.meta["id"] in ids)
        x, y = nt.build(frames, border)
        xs.append(x)
        ys.append(y)
        print(f"tuning pool, seed {seed}: {len(x)} frames, {time.time() - t0:.0f} s", flush=True)
    t0 = time.time()
    x, y = nt.build(synthetic_frames(), border)
    xs.append(x)
    ys.append(y)
    print(f"generated scenes and empty tables: {len(x)} frames, {time.time() - t0:.0f} s", flush=True)
    x, y = np.concatenate(xs), np.concatenate(ys)
    net = nt.train(x, y, args.epochs, log=lambda s: print(s, flush=True))
    nt.export(net, args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
