#!/usr/bin/env python3
"""Time the arm bridge's control step: URDF forward kinematics, Jacobian, damped least squares.

``python bench/bench_bridge.py [--n 5000]`` prints the median and p95 of one
``ArmBridge.update`` with a camera twist (what arm_bridge_node does at 100 Hz), and of
``ArmChain.fk`` and ``ArmChain.jacobian`` alone, at random joint angles within the limits.
"""
import argparse
import time

import numpy as np

from fastorient.control.arm_bridge import ArmBridge
from fastorient.control.arm_kinematics import ArmChain
from fastorient.sim.robot import urdf_path


def _time(fn, n):
    out = np.empty(n)
    for i in range(n):
        t0 = time.perf_counter()
        fn(i)
        out[i] = time.perf_counter() - t0
    return np.median(out) * 1e6, np.percentile(out, 95) * 1e6


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=5000, help="calls timed per figure")
    args = ap.parse_args()
    chain = ArmChain.from_urdf(urdf_path())
    rng = np.random.default_rng(0)
    qs = rng.uniform(chain.lower * 0.5, chain.upper * 0.5, size=(args.n, chain.n_joints))
    bridge = ArmBridge(chain)

    def update(i):
        bridge.command_twist([0.02, -0.01, 0.05, 0.0, 0.0, 0.1], i * 0.01)
        bridge.update(qs[i], i * 0.01)

    for name, fn in (("ArmChain.fk", lambda i: chain.fk(qs[i])),
                     ("ArmChain.jacobian", lambda i: chain.jacobian(qs[i])),
                     ("ArmBridge.update (twist)", update)):
        med, p95 = _time(fn, args.n)
        print(f"{name:28s} median {med:7.1f} us   p95 {p95:7.1f} us")


if __name__ == "__main__":
    main()
