#!/usr/bin/env python3
"""Does automatic wrist control take work off the user? A scripted user, with it on and off.

``python bench/bench_teleop.py [--n 50] [--seed 0] [--jobs 2] [--out out/bench_teleop]``

Each of ``--n`` seeded scenes (the paper's five objects x the five backgrounds, on the top,
angulated and variable approaches, the object's yaw drawn from the seed, the camera starting at
the approach start shifted up to ``--offset`` m in the image plane) is run twice, with automatic
wrist control on and off, by the same scripted user (fastorient.teleop.user_model: reaction
time, intermittent corrections, noise; seeded). Lock-step, without ROS
(fastorient.eval.teleop_trial): the user's Joy -> JoystickMapper -> TeleopArbiter -> camera twist
-> ArmBridge -> SimDriver; every wrist frame -> FastOrient -> AutoWrist -> the bridge's wrist
target; the grasp press -> the grasp supervisor from where the camera is (LockstepRobot). The
settings are the launch's: config/teleop_joy.yaml + config/pads/xbox.yaml, config/auto_wrist.yaml.

Printed per condition: success (held and lifted 8 cm, the simulator's truth, which only scores
and stands for the user's eyes), time to lift (simulated seconds from the start; successes),
user inputs (stick onsets + button presses, fastorient.teleop.input_counter), and the paired
differences on the scenes both conditions lifted (all, elongated and round objects). Per-trial
rows go to OUT/trials.csv and OUT/trials.json, the summary to OUT/summary.json;
``--summarize OUT/trials.json`` prints (and rewrites) the summary of an earlier run. Lock-step:
the figures depend on the seeds and the code only, not on the machine's load (the wall time does).

The side (``lateral``) approach is left out: from the side the object's angle in the image is
not the axis the fingers close across (the supervisor grasps from above after a tilted view),
so "align the wrist in the image" is not the user's task there.
"""
import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")   # 6x6 solves: BLAS threads only fight over the cores

import argparse  # noqa: E402
import csv  # noqa: E402
import dataclasses  # noqa: E402
import json  # noqa: E402
import multiprocessing  # noqa: E402
import shlex  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import yaml  # noqa: E402
from tqdm import tqdm  # noqa: E402

from fastorient.sim.backgrounds import BACKGROUND_NAMES  # noqa: E402
from fastorient.sim.objects import PAPER_SIM_OBJECTS, get_object  # noqa: E402
from fastorient.teleop.auto_wrist import AutoWristConfig  # noqa: E402
from fastorient.teleop.joystick import JoystickConfig  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
APPROACHES = ("top", "angulated", "variable")
_WORLD = None


def _fields(cls, mapping):
    names = {f.name for f in dataclasses.fields(cls)}
    return {k: v for k, v in mapping.items() if k in names}


def load_settings(pad_name="xbox"):
    """(JoystickConfig, AutoWristConfig, grasp_view_timeout) from the launch's YAML files."""
    common = yaml.safe_load((ROOT / "config" / "teleop_joy.yaml").read_text()) or {}
    pad_file = ROOT / "config" / "pads" / f"{pad_name}.yaml"
    pad = yaml.safe_load(pad_file.read_text()) if pad_file.exists() else {}
    joy = JoystickConfig(**_fields(JoystickConfig, {**common, **(pad or {})}))
    aw = yaml.safe_load((ROOT / "config" / "auto_wrist.yaml").read_text()) or {}
    return joy, AutoWristConfig(**_fields(AutoWristConfig, aw)), float(common.get("grasp_view_timeout", 0.5))


def scenes(n, seed0, max_offset, objects=PAPER_SIM_OBJECTS, backgrounds=BACKGROUND_NAMES,
           approaches=APPROACHES):
    """n scenes: every object on every background in turn, the approaches cycling."""
    out = []
    for i in range(n):
        seed = seed0 + i
        rng = np.random.default_rng(seed + 7919)
        out.append(dict(object=objects[i % len(objects)],
                        background=backgrounds[(i // len(objects)) % len(backgrounds)],
                        approach=approaches[i % len(approaches)], seed=seed,
                        start_offset=tuple(round(float(v), 4) for v in rng.uniform(-max_offset, max_offset, 2))))
    return out


def _init_worker():
    global _WORLD
    from fastorient.sim.world import SimWorld
    _WORLD = SimWorld()


def _run(job):
    from fastorient.eval.teleop_trial import run_teleop_trial
    scene, auto_wrist, opts = job
    joy, aw, view_timeout = load_settings(opts["pad"])
    res = run_teleop_trial(_WORLD, scene["object"], scene["background"], scene["approach"], scene["seed"],
                           auto_wrist, user_seed=scene["seed"], start_offset=scene["start_offset"], pad=joy,
                           auto_wrist_config=aw, max_time=opts["max_time"], camera_rate=opts["camera_rate"],
                           grasp_view_timeout=view_timeout)
    return res.to_dict()


def _median(values):
    values = [v for v in values if v is not None]
    return float(np.median(values)) if values else float("nan")


def summarize(rows):
    """Per condition: n, successes, medians (time to lift over successes; inputs over all)."""
    out = {}
    for on in (True, False):
        rs = [r for r in rows if r["auto_wrist"] == on]
        ok = [r for r in rs if r["success"]]
        out["on" if on else "off"] = {
            "n": len(rs), "success": len(ok), "success_rate": len(ok) / len(rs) if rs else float("nan"),
            "median_lift_time_s": _median([r["lift_time_s"] for r in ok]),
            "p25_lift_time_s": float(np.percentile([r["lift_time_s"] for r in ok], 25)) if ok else float("nan"),
            "p75_lift_time_s": float(np.percentile([r["lift_time_s"] for r in ok], 75)) if ok else float("nan"),
            "median_inputs": _median([r["inputs"] for r in rs]),
            "mean_inputs": float(np.mean([r["inputs"] for r in rs])) if rs else float("nan"),
            "median_inputs_success": _median([r["inputs"] for r in ok]),
            "median_wrist_presses": _median([r["presses_wrist"] for r in rs]),
            "median_stick_onsets": _median([r["stick_onsets"] for r in rs]),
            "median_first_press_s": _median([r["first_press_s"] for r in rs]),
            "median_wrist_error_at_press_deg": _median([r["wrist_error_at_press_deg"] for r in rs]),
            "ends": {e: sum(r["end"] == e for r in rs) for e in sorted({r["end"] for r in rs})},
        }
    by_seed = {}
    for r in rows:
        by_seed.setdefault(r["seed"], {})[r["auto_wrist"]] = r
    both = [p for p in by_seed.values() if len(p) == 2 and p[True]["success"] and p[False]["success"]]
    # Round objects have no axis to align: both conditions are the same task there.
    for key, pairs in (("paired", both), ("paired_elongated", [p for p in both if not _round(p[True])]),
                       ("paired_round", [p for p in both if _round(p[True])])):
        saved_t = [p[False]["lift_time_s"] - p[True]["lift_time_s"] for p in pairs]
        saved_i = [p[False]["inputs"] - p[True]["inputs"] for p in pairs]
        out[key] = {
            "n_both_lifted": len(pairs),
            "median_lift_time_saved_s": _median(saved_t),
            "mean_lift_time_saved_s": float(np.mean(saved_t)) if pairs else float("nan"),
            "median_inputs_saved": _median(saved_i),
            "mean_inputs_saved": float(np.mean(saved_i)) if pairs else float("nan"),
            "on_fewer_inputs": sum(d > 0 for d in saved_i), "on_more_inputs": sum(d < 0 for d in saved_i),
            "on_faster": sum(d > 0 for d in saved_t),
            "median_lift_time_on_s": _median([p[True]["lift_time_s"] for p in pairs]),
            "median_lift_time_off_s": _median([p[False]["lift_time_s"] for p in pairs]),
            "mean_inputs_on": float(np.mean([p[True]["inputs"] for p in pairs])) if pairs else float("nan"),
            "mean_inputs_off": float(np.mean([p[False]["inputs"] for p in pairs])) if pairs else float("nan"),
        }
    return out


def _round(row) -> bool:
    return get_object(row["object"]).round


def _print(summary, command, wall):
    if command:
        print(f"\n$ {command}" + (f"\n(wall time {wall / 60:.1f} min)" if wall else ""))
    print()
    print(f"{'automatic wrist':16s} {'n':>4s} {'success':>14s} {'time to lift, median [p25-p75]':>32s} "
          f"{'inputs, median (mean)':>22s} {'wrist presses':>14s} {'first press':>12s} "
          f"{'wrist error at press':>21s}")
    for key, name in (("on", "on"), ("off", "off (buttons)")):
        s = summary[key]
        print(f"{name:16s} {s['n']:4d} {s['success']:5d} ({100 * s['success_rate']:5.1f}%) "
              f"{s['median_lift_time_s']:17.2f} s [{s['p25_lift_time_s']:.2f}-{s['p75_lift_time_s']:.2f}] "
              f"{s['median_inputs']:15.1f} ({s['mean_inputs']:.2f}) {s['median_wrist_presses']:14.1f} "
              f"{s['median_first_press_s']:10.2f} s {s['median_wrist_error_at_press_deg']:17.1f} deg")
    print("\npaired (same scene, same user), on the scenes both conditions lifted -- saved by automatic "
          "wrist control, median (mean):")
    for key, name in (("paired", "all objects"), ("paired_elongated", "elongated objects"),
                      ("paired_round", "round objects")):
        p = summary[key]
        print(f"  {name:18s} n={p['n_both_lifted']:3d}: time to lift {p['median_lift_time_saved_s']:+.2f} s "
              f"({p['mean_lift_time_saved_s']:+.2f}), inputs {p['median_inputs_saved']:+.1f} "
              f"({p['mean_inputs_saved']:+.2f}); on took fewer inputs in {p['on_fewer_inputs']}, more in "
              f"{p['on_more_inputs']}, less time in {p['on_faster']}")
    print("ends:", {k: summary[k]["ends"] for k in ("on", "off")})


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=50, help="scenes (each run with automatic wrist on and off)")
    ap.add_argument("--seed", type=int, default=0, help="the first scene's seed")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes (one simulator each)")
    ap.add_argument("--offset", type=float, default=0.06, help="[m] largest camera start offset")
    ap.add_argument("--max-time", type=float, default=60.0, help="[simulated s] per trial")
    ap.add_argument("--camera-rate", type=float, default=15.0, help="[Hz] wrist frames while driving")
    ap.add_argument("--pad", default="xbox", help="config/pads/NAME.yaml")
    ap.add_argument("--out", default=str(ROOT / "out" / "bench_teleop"))
    ap.add_argument("--summarize", metavar="TRIALS_JSON", help="only print the summary of an earlier run")
    args = ap.parse_args(argv)
    if args.summarize:      # again from the rows (the summary.json beside them is rewritten)
        trials = Path(args.summarize)
        summary_file = trials.parent / "summary.json"
        old = json.loads(summary_file.read_text()) if summary_file.exists() else {}
        summary = summarize(json.loads(trials.read_text()))
        summary_file.write_text(json.dumps({"command": old.get("command"), "wall_time_s": old.get("wall_time_s"),
                                            **summary}, indent=2) + "\n")
        _print(summary, old.get("command"), old.get("wall_time_s"))
        return
    if args.n < 1 or args.jobs < 1:
        ap.error("--n and --jobs must be >= 1")
    command = "python bench/bench_teleop.py " + " ".join(shlex.quote(a) for a in (argv or sys.argv[1:]))
    opts = {"max_time": args.max_time, "camera_rate": args.camera_rate, "pad": args.pad}
    jobs = [(s, on, opts) for s in scenes(args.n, args.seed, args.offset) for on in (True, False)]
    wall0 = time.perf_counter()
    rows = []
    # fork: the parent has no simulator (each worker opens its own); a spawned child would import
    # fastorient from the source tree ahead of the catkin devel space that holds _visp_servo.
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(args.jobs, initializer=_init_worker) as pool:
        for row in tqdm(pool.imap_unordered(_run, jobs), total=len(jobs), desc="teleop trials", unit="trial"):
            rows.append(row)
    rows.sort(key=lambda r: (r["seed"], not r["auto_wrist"]))
    wall = time.perf_counter() - wall0
    summary = summarize(rows)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "trials.json").write_text(json.dumps(rows, indent=1) + "\n")
    with open(out / "trials.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        for r in rows:
            writer.writerow({k: ";".join(map(str, v)) if isinstance(v, (list, tuple)) else v
                             for k, v in r.items()})
    (out / "summary.json").write_text(json.dumps({"command": command, "wall_time_s": round(wall, 1),
                                                  **summary}, indent=2) + "\n")
    _print(summary, command, wall)
    print(f"\nper-trial rows: {out / 'trials.csv'}, {out / 'trials.json'}; summary: {out / 'summary.json'}")


if __name__ == "__main__":
    main()
