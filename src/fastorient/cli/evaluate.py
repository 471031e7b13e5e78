"""The paper's evaluation, simulated: ``fastorient-evaluate --out DIR`` (``make evaluate``).

Runs, in both FastOrient modes:

- the main evaluation: the paper's 6 setups x 26 objects x 10 reaches of a hand-held camera
  (15 frames during the 35 -> 20 cm reach), detection and orientation classes from the true
  masks (:mod:`fastorient.eval.main_eval`, :mod:`fastorient.eval.detection`);
- the grasp test: 5 objects x 5 backgrounds x 3 approaches x 10, the paper's method (turn the
  wrist, reach in, no servo; both modes) and the project's full pipeline (improved mode, or the
  modes of ``--full-modes``) (:mod:`fastorient.eval.grasp_test`).

Writes into ``--out``: ``trials.jsonl`` (append-only, one line per trial with its
``trial_id``; a run started again after a kill goes on where it stopped), ``report.md`` (the
paper's numbers beside both modes for every class and setup) and ``figures/`` (bars per
setup, repeatability boxplots, grasp bars, galleries of the worst overlays and of random
trials). ``--workers N`` processes (default: all cores) or ``--ray ADDRESS`` (Ray tasks on a
cluster; ``local`` for Ray's local mode) give the same records as one worker. ``--quick`` runs a
small subset (a few minutes at most) into the same kind of folder.
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")   # before numpy: see fastorient.eval.parallel
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import shlex  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import List, Optional  # noqa: E402

from fastorient.eval.grasp_test import (GRASP_APPROACHES, GRASP_BACKGROUNDS, GraspChunk,  # noqa: E402
                                        grasp_chunks)
from fastorient.eval.main_eval import main_chunks  # noqa: E402
from fastorient.eval.parallel import run_tasks  # noqa: E402
from fastorient.eval.store import TrialStore  # noqa: E402
from fastorient.sim.objects import OBJECT_NAMES, PAPER_SIM_OBJECTS  # noqa: E402
from fastorient.sim.setups import SETUP_KEYS  # noqa: E402

#: --quick: every setup with three objects (a lying coloured one, one with steel parts, a
#: standing one), two reaches; two grasp cells per variant, one repetition; 4-tile galleries.
QUICK_OBJECTS = ("banana", "red_tool", "can")
QUICK_REPS = 2
QUICK_GRASPS = {"paper_method": (("banana", "beige", "top"), ("red_tool", "dark", "lateral")),
                "full_pipeline": (("banana", "beige", "top"), ("red_bottle", "open_lab", "angulated"))}


def _names(kind, value, valid):
    names = [v for v in value.split(",") if v]
    bad = [n for n in names if n not in valid]
    if bad:
        raise SystemExit(f"unknown {kind} {bad[0]!r}; valid: {', '.join(valid)}")
    return names


def build_tasks(args) -> list:
    """The chunks this invocation asks for."""
    tasks = []
    full_modes = tuple(_names("mode", args.full_modes, ("paper", "improved")))
    if args.quick:
        if args.only in ("all", "main"):
            tasks += main_chunks(SETUP_KEYS, QUICK_OBJECTS, range(QUICK_REPS))
        if args.only in ("all", "grasp"):
            for variant, cells in QUICK_GRASPS.items():
                modes = ("paper", "improved") if variant == "paper_method" else full_modes
                tasks += [GraspChunk(variant, o, b, a, (0,), modes) for o, b, a in cells]
        return tasks
    if args.only in ("all", "main"):
        setups = _names("setup", args.setups, SETUP_KEYS) if args.setups else SETUP_KEYS
        objects = _names("object", args.objects, OBJECT_NAMES) if args.objects else OBJECT_NAMES
        tasks += main_chunks(setups, objects, range(args.reps))
    if args.only in ("all", "grasp"):
        backgrounds = (_names("background", args.backgrounds, GRASP_BACKGROUNDS) if args.backgrounds
                       else GRASP_BACKGROUNDS)
        tasks += grasp_chunks(range(args.grasp_reps), PAPER_SIM_OBJECTS, backgrounds,
                              GRASP_APPROACHES, full_modes=full_modes)
    return tasks


def write_outputs(out: Path, meta: dict, gallery: bool = True, workers_world=None, tiles: int = 8) -> Path:
    """report.md and figures/ from everything in out/trials.jsonl."""
    from fastorient.eval.figures import all_figures
    from fastorient.eval.report import render_report
    records = TrialStore(out / "trials.jsonl").records()
    figures = all_figures(records, out / "figures")
    if gallery and any(r.get("kind") == "main" for r in records):
        from fastorient.eval import gallery as gal
        from fastorient.sim.hand_scene import HandWorld
        world = workers_world or HandWorld()
        try:
            for mode in ("paper", "improved"):
                picked = gal.worst(records, mode, n=tiles)
                if picked:
                    figures.append(gal.gallery(world, picked, out / "figures" / f"gallery_worst_{mode}.png",
                                               f"The worst trials, {mode} mode"))
            figures.append(gal.gallery(world, gal.sample(records, n=tiles), out / "figures" / "gallery_random.png",
                                       "Trials picked at random (seed 0)"))
        finally:
            if workers_world is None:
                world.close()
    path = out / "report.md"
    path.write_text(render_report(records, meta, figures))
    return path


def main(argv: Optional[List[str]] = None) -> int:
    """Entry point; returns the exit status."""
    ap = argparse.ArgumentParser(prog="fastorient-evaluate", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/evaluate", help="output folder (default out/evaluate)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                    help="worker processes (default: all cores)")
    ap.add_argument("--ray", metavar="ADDRESS", default=None,
                    help="run the trials as Ray tasks on this cluster ('local': Ray's local mode)")
    ap.add_argument("--quick", action="store_true", help="a small subset (a few minutes)")
    ap.add_argument("--only", choices=("all", "main", "grasp"), default="all", help="which part to run")
    ap.add_argument("--setups", default="", help="comma-separated subset of the setups")
    ap.add_argument("--objects", default="", help="comma-separated subset of the 26 objects")
    ap.add_argument("--backgrounds", default="",
                    help="comma-separated subset of the grasp test's 5 backgrounds")
    ap.add_argument("--reps", type=int, default=10, help="reaches per object and setup (default 10)")
    ap.add_argument("--grasp-reps", type=int, default=10, help="repetitions per grasp cell (default 10)")
    ap.add_argument("--full-modes", default="improved",
                    help="modes of the full-pipeline grasps (default improved; 'paper,improved' for both)")
    ap.add_argument("--no-gallery", action="store_true", help="skip the overlay galleries")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    if args.workers < 1 or args.reps < 1 or args.grasp_reps < 1:
        print("--workers, --reps and --grasp-reps must be >= 1", file=sys.stderr)
        return 2
    out = Path(args.out)
    store = TrialStore(out / "trials.jsonl")
    if store.repaired:
        print(f"trials.jsonl: cut {store.repaired} bytes of a line left half written", file=sys.stderr)
    tasks = build_tasks(args)
    total = sum(len(t.trial_ids()) for t in tasks)
    have = sum(tid in store.done for t in tasks for tid in t.trial_ids())
    print(f"{total} trials asked for, {have} already in {out / 'trials.jsonl'}; "
          f"{'Ray at ' + args.ray if args.ray else str(args.workers) + ' worker(s)'}", file=sys.stderr)
    t0 = time.perf_counter()
    try:
        written = run_tasks(tasks, store, workers=args.workers, ray_address=args.ray,
                            progress=not args.quiet)
    except KeyboardInterrupt:
        done = sum(tid in store.done for t in tasks for tid in t.trial_ids())
        print(f"\ninterrupted: {done} of {total} trials in {out / 'trials.jsonl'}; "
              "the same command goes on from there", file=sys.stderr)
        return 130
    wall = time.perf_counter() - t0
    meta = {"command": "fastorient-evaluate " + " ".join(shlex.quote(a) for a in (argv if argv is not None
                                                                                  else sys.argv[1:])),
            "written": written, "wall_s": wall, "workers": "Ray" if args.ray else args.workers,
            "note": " (resumed)" if have else ""}
    report = write_outputs(out, meta, gallery=not args.no_gallery, tiles=4 if args.quick else 8)
    print(f"{written} trials in {wall:.0f} s; report: {report}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
