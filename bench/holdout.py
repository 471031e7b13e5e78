#!/usr/bin/env python3
"""FastOrient on held-out hard cases rendered with PyBullet (issue 14; a measurement, not a test).

Classes of hard cases (gray on gray, metallic, white on white, black on dark, real-photo tables,
highlights, cast shadows, border clutter, reaching the border, larger than the view, touching
objects, real meshes) from the ``holdout`` pool (real photographs and pybullet_data meshes) or
the ``tuning`` pool (the project's own textures and objects: tune on this one only). Prints per
class and mode: n, detected %, elongated n, within-10 deg %, and the totals; writes
``OUT/holdout.md``, ``OUT/gallery.png`` (and ``gallery_paper.png``) and ``OUT/results.jsonl``.
With ``--cache DIR`` the rendered cases are kept there (PNG + JSON lines) and loaded, not
rendered, on the next run. See ``fastorient.eval.holdout``.

    python bench/holdout.py [--pool holdout] [--n-per-class 40] [--seed 0] [--out out/holdout]
                            [--mode both] [--workers 2] [--cache DIR] [--classes a,b]
                            [--target-net ONNX]
"""
from __future__ import annotations

import argparse
import os
import sys


def main(argv=None) -> int:
    from fastorient.cli.net_option import add_target_net_option, use_target_net_option
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pool", choices=("holdout", "tuning"), default="holdout")
    ap.add_argument("--n-per-class", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="out/holdout")
    ap.add_argument("--mode", choices=("improved", "paper", "both"), default="both")
    ap.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--cache", default=None, help="folder to keep (and reuse) the rendered cases")
    ap.add_argument("--classes", default=None, help="comma-separated subset of the classes")
    add_target_net_option(ap)
    args = ap.parse_args(argv)
    use_target_net_option(ap, args)  # before the workers start: they read it from the environment
    from fastorient.eval.holdout.cache import write_readme
    from fastorient.eval.holdout.report import run
    from fastorient.eval.holdout.scenes import CLASSES
    classes = CLASSES if not args.classes else tuple(c for c in args.classes.split(",") if c)
    bad = [c for c in classes if c not in CLASSES]
    if bad:
        ap.error(f"unknown classes {bad}; choose from {', '.join(CLASSES)}")
    modes = ("improved", "paper") if args.mode == "both" else (args.mode,)
    run(args.pool, args.n_per_class, args.seed, args.out, modes, args.workers, args.cache, classes)
    if args.cache:
        write_readme(args.cache, args.pool, args.n_per_class, args.seed)
    return 0


if __name__ == "__main__":
    sys.exit(main())
