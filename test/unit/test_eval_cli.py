"""fastorient-evaluate --quick, killed midway and started again, has every trial exactly once,
and writes report.md and the figures (the paper's numbers beside both modes)."""
import json
import os
import signal
import subprocess
import sys
import time

from fastorient.cli.evaluate import QUICK_GRASPS, QUICK_OBJECTS, QUICK_REPS
from fastorient.sim.setups import SETUP_KEYS


def expected_ids():
    ids = {f"main/{s}/{o}/r{r:02d}/{m}" for s in SETUP_KEYS for o in QUICK_OBJECTS
           for r in range(QUICK_REPS) for m in ("paper", "improved")}
    for variant, cells in QUICK_GRASPS.items():
        modes = ("paper", "improved") if variant == "paper_method" else ("improved",)
        ids |= {f"grasp/{variant}/{o}/{b}/{a}/r00/{m}" for o, b, a in cells for m in modes}
    return ids


def lines(path):
    return path.read_text().splitlines() if path.exists() else []


def test_quick_killed_midway_then_resumed_has_every_trial_once(tmp_path):
    out = tmp_path / "quick"
    cmd = [sys.executable, "-m", "fastorient.cli.evaluate", "--quick", "--out", str(out), "--workers", "2",
           "--quiet"]
    first = subprocess.Popen(cmd + ["--no-gallery"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True)
    trials = out / "trials.jsonl"
    deadline = time.monotonic() + 150
    while len(lines(trials)) < 10 and time.monotonic() < deadline and first.poll() is None:
        time.sleep(0.5)
    os.killpg(first.pid, signal.SIGKILL)            # the run and its workers, mid-way
    first.wait()
    killed_at = len(lines(trials))
    assert 0 < killed_at < len(expected_ids())
    with trials.open("a") as fh:                      # as if killed in the middle of a write
        fh.write('{"trial_id": "main/beige_top/banana/r01/pa')
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=400)
    assert done.returncode == 0, done.stderr[-2000:]
    records = [json.loads(x) for x in lines(trials)]
    ids = [r["trial_id"] for r in records]
    assert len(ids) == len(set(ids))                  # nothing twice
    assert set(ids) == expected_ids()                 # nothing lost
    report = (out / "report.md").read_text()
    for text in ("| detected | 94.8 |", "Beige Table + Top", "Open Lab + Variable", "Grasp test",
                 "Repeatability"):
        assert text in report
    figures = {p.name for p in (out / "figures").iterdir()}
    assert {"detection_by_setup.png", "orientation_by_setup.png", "grasp.png",
            "gallery_worst_paper.png", "gallery_random.png"} <= figures
    assert any(n.startswith("repeatability_") for n in figures)
