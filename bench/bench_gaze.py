#!/usr/bin/env python3
"""Gaze teleoperation in lock-step: seeded trials, 2-3 objects each, the simulated user looks at one.

``python bench/bench_gaze.py [--trials 50] [--seed 0] [--transport zmq|direct] [--confirm dwell]
[--out out/bench_gaze.json]`` runs :func:`fastorient.eval.gaze_trial.run_gaze_trial` (the user's
gaze through Pupil's network API over loopback sockets, I-DT fixations, the gaze reach, FastOrient
on the wrist camera, the grasp supervisor; no ROS) on the beige, white and dark tables in turn,
and prints, per trial and in all: success (the looked-at object lifted 8 cm and held), the time
from the first fixation to the lift (simulated seconds), and wrong-object grasps (another object
lifted; the target is 0).
"""
import argparse
import json
import os
import sys
import time

import numpy as np

from fastorient.eval.gaze_trial import run_gaze_trial
from fastorient.gaze.reach import ReachConfig
from fastorient.sim.world import SimWorld

BACKGROUNDS = ("beige", "white", "dark")


def _pct(values, q):
    return float(np.percentile(values, q)) if values else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=50, help="seeded trials (>= 50 for the README figure)")
    ap.add_argument("--seed", type=int, default=0, help="first seed")
    ap.add_argument("--transport", choices=("zmq", "direct"), default="zmq",
                    help="zmq: Pupil's network API over loopback (the real client); direct: no sockets")
    ap.add_argument("--confirm", choices=("dwell", "double_blink", "button"), default="dwell")
    ap.add_argument("--timeout", type=float, default=60.0, help="[s, simulated] per trial")
    ap.add_argument("--out", default="", help="write every trial as JSON here")
    args = ap.parse_args()
    if args.confirm != "dwell":
        sys.exit("the simulated user confirms by dwell only in the bench (the others need their event)")
    world = SimWorld()
    rows = []
    wall0 = time.perf_counter()
    try:
        for i in range(args.trials):
            seed = args.seed + i
            r = run_gaze_trial(world, seed, n_objects=2 + seed % 2, background=BACKGROUNDS[seed % 3],
                               transport=args.transport, reach_config=ReachConfig(confirm=args.confirm),
                               timeout=args.timeout)
            rows.append(r.to_dict())
            t = "-" if r.fixation_to_lift_s is None else f"{r.fixation_to_lift_s:5.1f} s"
            print(f"seed {seed:4d} {r.background:6s} {len(r.objects)} objects, looks at {r.objects[r.target]:11s} "
                  f"{'OK   ' if r.success else 'WRONG' if r.wrong_object else 'miss '} fixation->lift {t:>7s} "
                  f"grasps {r.grasps} markers {len(r.markers)} wall {r.wall_s:5.1f} s  {r.reason}", flush=True)
    finally:
        world.close()
    n = len(rows)
    ok = [r for r in rows if r["success"]]
    times = [r["fixation_to_lift_s"] for r in ok if r["fixation_to_lift_s"] is not None]
    wrong = sum(r["wrong_object"] for r in rows)
    print(f"\ngaze trials: {n} ({args.transport}, confirm {args.confirm}), "
          f"{sum(len(r['objects']) == 3 for r in rows)} with 3 objects")
    print(f"success: {len(ok)}/{n} ({100.0 * len(ok) / max(n, 1):.1f}%)")
    print(f"first fixation -> lift [s, simulated]: median {_pct(times, 50):.1f}, p95 {_pct(times, 95):.1f}, "
          f"max {max(times) if times else float('nan'):.1f}")
    print(f"wrong-object grasps: {wrong}")
    print(f"grasp attempts: {sum(r['grasps'] for r in rows)}, wall time {time.perf_counter() - wall0:.0f} s")
    if args.out:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        with open(args.out, "w") as f:
            json.dump(rows, f, indent=1)
        print(f"trials written to {args.out}")


if __name__ == "__main__":
    main()
