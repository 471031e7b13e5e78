#!/usr/bin/env python3
"""Paper mode vs improved mode on generated scenes (a measurement, not a test).

For each random scene of :func:`fastorient.vision.synthetic.random_scene` with an elongated
target (elongation >= 1.5), counts a success when the target is found and its orientation is
within 10 degrees of the truth; prints the rates overall and per background / shape / condition.

    python bench/compare_modes.py [--n 400] [--seed 100] [--target-net ONNX]
"""
from __future__ import annotations

import argparse
import collections
import math

import numpy as np

from fastorient import FastOrient, Params
from fastorient.cli.net_option import add_target_net_option, use_target_net_option
from fastorient.vision.axial import axial_difference
from fastorient.vision.synthetic import random_scene
from fastorient.vision.target_net import describe_network


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=400)
    ap.add_argument("--seed", type=int, default=100)
    ap.add_argument("--tolerance", type=float, default=10.0, help="degrees")
    add_target_net_option(ap)
    args = ap.parse_args(argv)
    use_target_net_option(ap, args)
    modes = {"improved": FastOrient(), "paper": FastOrient(Params(mode="paper"))}
    ok = {m: collections.defaultdict(list) for m in modes}
    errs = {m: [] for m in modes}
    for i in range(args.n):
        scene = random_scene(args.seed + i)
        if scene.target_object.elongation < 1.5:
            continue
        for m, fo in modes.items():
            det = fo.detect(scene.rgb)
            err = abs(math.degrees(axial_difference(det.object_angle, scene.target_angle))) \
                if det.found else math.inf
            errs[m].append(err)
            for tag in ("all",) + scene.tags:
                ok[m][tag].append(err <= args.tolerance)
    print(f"paper vs improved: {len(errs['improved'])} generated scenes with an elongated target "
          f"(seeds {args.seed}..{args.seed + args.n - 1}); success = found and within "
          f"{args.tolerance:g} deg")
    print(f"  the learned target's network: {describe_network()}")
    for tag in sorted(ok["improved"], key=lambda t: (t != "all", t)):
        imp, pap = ok["improved"][tag], ok["paper"][tag]
        print(f"  {tag:<11} n={len(imp):4d}   improved {100 * np.mean(imp):5.1f}%   "
              f"paper {100 * np.mean(pap):5.1f}%")
    for m in modes:
        e = np.array(errs[m])
        found = np.isfinite(e)
        print(f"  {m:<8}: found {100 * found.mean():5.1f}%, median error of found "
              f"{np.median(e[found]):.2f} deg")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
