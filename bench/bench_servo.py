#!/usr/bin/env python3
"""Time one ViSP moment-servo step on a 640x480 mask, and a closed loop to convergence.

Prints figures only (no assertions):

    .venv/bin/python bench/bench_servo.py [--repeat N]

The target is a 9 cm x 3 cm ellipse seen face-on; the step times are the median and the 95th
percentile over N calls of a step (the three features xn, yn, an; the wrist is held), with a
uint8 and a bool mask, plus the moments alone (``measure``). The closed loop moves a simulated
camera (10 Hz, gain 1) from 35 cm with a lateral offset to the 20 cm grasp distance; the target's
angle in the image stays (the servo never rotates the camera).
"""
import argparse
import math
import time

import cv2
import numpy as np

from fastorient.control import _visp_servo
from fastorient.control.servo import VispMomentServo

WIDTH, HEIGHT, F = 640, 480, 600.0
CX, CY = (WIDTH - 1) / 2.0, (HEIGHT - 1) / 2.0
K = np.array([[F, 0, CX], [0, F, CY], [0, 0, 1.0]])


def render(tx, ty, tz, angle, semi=(0.045, 0.015)):
    """Mask of a face-on ellipse at (tx, ty, tz) m, long axis at ``angle`` (on screen, CCW)."""
    center = (F * tx / tz + CX, F * ty / tz + CY)
    axes = (F * semi[0] / tz, F * semi[1] / tz)
    mask = np.zeros((HEIGHT, WIDTH), np.uint8)
    cv2.ellipse(mask, (center, (2 * axes[0], 2 * axes[1]), -math.degrees(angle)), 255, -1)
    return mask


def timed(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    times = np.array(times) * 1e3
    return float(np.median(times)), float(np.percentile(times, 95))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=300)
    args = parser.parse_args()

    desired = float((render(0, 0, 0.2, 0) > 0).sum())
    servo = _visp_servo.MomentServo(F, F, CX, CY, WIDTH, HEIGHT, desired, 0.2)
    mask = render(0.04, -0.02, 0.35, 0.5)
    print(f"ViSP {_visp_servo.VISP_VERSION}, moment order {_visp_servo.MOMENT_ORDER}, "
          f"mask {WIDTH}x{HEIGHT}, target {int((mask > 0).sum())} px")
    for label, fn in (("measure (moments only)", lambda: servo.measure(mask)),
                      ("step, wrist held (xn, yn, an)", lambda: servo.step(mask)),
                      ("step, bool mask (converted)", lambda: servo.step(mask > 0))):
        median, p95 = timed(fn, args.repeat)
        print(f"  {label:32s} median {median:6.2f} ms   p95 {p95:6.2f} ms")

    # Closed loop on the ideal face-on geometry: the camera moves by the twist each 0.1 s.
    loop = VispMomentServo.from_k(K, WIDTH, HEIGHT, desired, 0.2, gain=1.0, max_linear=0.1, max_angular=0.5)
    tx, ty, tz, angle = 0.04, -0.03, 0.35, 0.2
    for step in range(1, 301):
        command = loop.step(render(tx, ty, tz, angle))
        if command.converged:
            break
        vx, vy, vz = command.twist[:3] * 0.1
        # Face-on target: a camera move (vx, vy, vz) shifts it by minus that in the camera frame
        # (the twist has no rotation).
        tx, ty, tz = tx - vx, ty - vy, tz - vz
    print(f"closed loop 35 cm -> 20 cm, offset (4, -3) cm, angle {angle} rad held: "
          f"converged={command.converged} after {step} steps ({step * 0.1:.1f} s at 10 Hz); final depth "
          f"{tz * 100:.2f} cm, offset ({tx * 1000:.1f}, {ty * 1000:.1f}) mm, measured angle "
          f"{command.object_angle:.3f} rad")


if __name__ == "__main__":
    main()
