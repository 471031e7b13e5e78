"""Benchmark of the simulator: wrist camera frame rate per renderer, physics rate vs real time.

Run: ``python bench/bench_sim.py [--frames 30]``. Prints, for TinyRenderer and the EGL plugin,
the milliseconds per 640x480 wrist frame (RGB, a real render each time, as while the arm moves)
in the default scene and in the cluttered open-lab scene, and how many times faster than real
time the physics (``fastorient.sim.physics.PHYSICS_RATE``, 240 Hz) runs with the arm holding
its pose.
"""
from __future__ import annotations

import argparse
import statistics
import time

from fastorient.sim.physics import PHYSICS_RATE, TIME_STEP
from fastorient.sim.world import SimWorld

SCENES = (("banana", "beige", "top"), ("red_bottle", "open_lab", "angulated"),
          ("red_tool", "desk", "lateral"))


def bench_renderer(renderer: str, frames: int) -> None:
    """Print render and physics figures for one renderer."""
    try:
        world = SimWorld(renderer=renderer)
    except RuntimeError as exc:
        print(f"{renderer:5s} unavailable: {exc}")
        return
    with world:
        for obj, background, approach in SCENES:
            world.reset(obj, background, approach, seed=0)
            world.camera_rgb()  # warm-up (the first EGL frames compile shaders)
            world.step(1)
            world.camera_rgb()
            times = []
            for _ in range(frames):
                world.step(1)
                # Render through the camera itself: SimWorld.camera_rgb() reuses the last image
                # while nothing has moved, which is what a still arm costs, not a moving one.
                pose = world.camera_pose()
                t0 = time.perf_counter()
                world.camera.render(pose.position, pose.rotation, segmentation=False)
                times.append(time.perf_counter() - t0)
            ms = statistics.median(times) * 1000
            print(f"{renderer:5s} {background:8s} {approach:9s} 640x480 wrist frame: "
                  f"median {ms:6.1f} ms  ({1000 / ms:5.1f} fps), max {max(times) * 1000:6.1f} ms")
        world.reset("banana", "beige", "top", seed=0)
        n = int(round(10 * PHYSICS_RATE))  # 10 simulated seconds
        t0 = time.perf_counter()
        world.step(n)
        wall = time.perf_counter() - t0
        print(f"{renderer:5s} physics: {n} steps of 1/{PHYSICS_RATE:g} s in {wall * 1000:.0f} ms = "
              f"{n * TIME_STEP / wall:.0f}x real time ({wall / n * 1e6:.0f} us/step)")
        t0 = time.perf_counter()
        world.move_along_approach(1.0)
        print(f"{renderer:5s} approach 0.35 -> 0.20 m (IK every 4 steps): "
              f"{(time.perf_counter() - t0) * 1000:.0f} ms wall for {world.sim_time:.2f} s simulated")
        t0 = time.perf_counter()
        world.reset("banana", "open_lab", "angulated", seed=1)
        print(f"{renderer:5s} reset (open_lab, angulated): {(time.perf_counter() - t0) * 1000:.0f} ms")


def main() -> None:
    """Command line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--renderers", nargs="+", default=["tiny", "egl"])
    args = parser.parse_args()
    for renderer in args.renderers:
        bench_renderer(renderer, args.frames)


if __name__ == "__main__":
    main()
