"""``fastorient-demo`` (``make demo``): one automatic grasp in the simulator, headless.

the scripted approach (35 -> 20 cm), then the grasp from there: ORIENT (FastOrient on 15 wrist
frames, the wrist rotation) -> SERVO (ViSP moments) ->
GRASP -> LIFT -> VERIFY on a simulated UR10 (default: the banana on the beige table, top
approach). Prints a short summary and writes to ``--out``:

- ``result.json``: object, background, approach, true_object_angle_deg,
  estimated_object_angle_deg, orientation_error_deg, servo_converged, grasp_success,
  lift_height_m, stage_times (simulated seconds per stage);
- ``trial.json``: everything the trial recorded;
- ``wrist_0_start.png`` ... ``wrist_6_end.png``: the wrist camera at each stage, with the
  FastOrient overlay (object axis blue, gripper axis yellow, outline) where it measured;
- ``outside_before.png``, ``outside_after.png``: the scene from outside.

Exit status: 0 when the object was grasped and lifted, 1 when not, 2 on a bad argument.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
from typing import List, Optional

from fastorient.sim.approaches import APPROACH_NAMES
from fastorient.sim.backgrounds import BACKGROUND_NAMES
from fastorient.sim.objects import OBJECT_NAMES


def _check(kind: str, value: str, valid) -> Optional[str]:
    if value in valid:
        return None
    return f"fastorient-demo: unknown {kind} {value!r}; valid {kind}s: {', '.join(valid)}"


def main(argv: Optional[List[str]] = None) -> int:
    """Entry point; returns the exit status."""
    ap = argparse.ArgumentParser(prog="fastorient-demo", description=__doc__.splitlines()[0])
    ap.add_argument("--object", default="banana", help="object name (default banana)")
    ap.add_argument("--background", default="beige", help="background name (default beige)")
    ap.add_argument("--approach", default="top", help="approach: " + ", ".join(APPROACH_NAMES))
    ap.add_argument("--yaw", type=float, default=None, help="object yaw on the table (deg; default from --seed)")
    ap.add_argument("--seed", type=int, default=0, help="scene seed (placement, clutter, yaw)")
    ap.add_argument("--out", default=os.path.join("out", "demo"), help="output folder (default out/demo)")
    ap.add_argument("--paper", action="store_true", help="FastOrient in the paper's mode")
    ap.add_argument("--gui", action="store_true", help="open PyBullet's GUI")
    args = ap.parse_args(argv)
    for kind, value, valid in (("object", args.object, OBJECT_NAMES), ("background", args.background, BACKGROUND_NAMES),
                               ("approach", args.approach, APPROACH_NAMES)):
        message = _check(kind, value, valid)
        if message:
            print(message, file=sys.stderr)
            return 2
    if args.seed < 0:
        print("fastorient-demo: --seed must be a non-negative integer", file=sys.stderr)
        return 2
    if args.yaw is not None and not math.isfinite(args.yaw):
        print("fastorient-demo: --yaw must be finite (degrees)", file=sys.stderr)
        return 2

    from fastorient.eval.trial import run_trial  # heavy imports after the argument checks
    yaw = None if args.yaw is None else math.radians(args.yaw)
    r = run_trial(args.object, args.background, args.approach, yaw=yaw, seed=args.seed, paper=args.paper,
                  out_dir=args.out, gui=args.gui)

    def deg(v):
        return "  --" if v is None else f"{v:6.1f}"

    print(f"scene      {r.object} on {r.background}, {r.approach} approach, yaw {r.yaw_deg:.1f} deg, "
          f"seed {r.seed}, FastOrient {r.mode} mode")
    print(f"object     true {deg(r.true_object_angle_deg)} deg   estimated {deg(r.estimated_object_angle_deg)} deg"
          f"   error {deg(r.orientation_error_deg)} deg   ({r.category}; {r.n_found}/15 frames)")
    print(f"wrist      rotation {r.wrist_rotation_deg:+.1f} deg" + ("   (round object: no rotation)" if r.round else ""))
    print(f"servo      {r.servo_iterations} iterations, {'converged' if r.servo_converged else 'not converged'}")
    print(f"grasp      {'SUCCESS' if r.grasp_success else 'FAILED'}: lifted {r.lift_height_m * 100:.1f} cm"
          + ("" if r.grasp_success else f" ({r.status}: {r.reason})"))
    print("stages     " + ", ".join(f"{k} {v:.2f} s" for k, v in r.stage_times.items())
          + f"  (simulated; wall {r.wall_time_s:.1f} s)")
    print(f"written    {args.out}/result.json and the wrist/outside pictures")
    return 0 if r.grasp_success else 1


if __name__ == "__main__":
    sys.exit(main())
