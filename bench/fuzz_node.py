#!/usr/bin/env python3
"""Fuzz a running fastorient_node with malformed and adversarial images (``make fuzz``; issue 13).

Starts its own ROS master on a free port and a fastorient_node with its defaults (loopback
only), then sends ``--n`` (10,000) images drawn by ``bench/fuzz_cases.py``: noise of every kind
and size, wrong encodings, NaN floats, zero/tiny/huge dimensions, bad steps, truncated and
over-long data, constant frames, pixel-scale patterns, stale and future stamps, and a few real
scenes as controls. Each image waits for its answer (the orientation with the same header) or,
for a stale or future stamp, for ~statistics to count it, so none is superseded. Then it asks
the ``estimate`` service for ``--estimate-frames`` (300) frames while real scenes stream, and
sends it bad requests (NaN, inf, negative, 1e308 timeouts, too many frames).

Prints, with the targets of issue 13: crashes (the node died, or a callback raised: a traceback
on /rosout) -- 0; found=true on garbage -- 0; the node's RSS after the warm-up and at the end
-- under 10 MB of growth; and the same RSS around the estimate. Exit status 1 when a target is
missed.

    python bench/fuzz_node.py [--n 10000] [--seed 0] [--estimate-frames 300]
"""
import argparse
import collections
import math
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import xmlrpc.client

import numpy as np

from bench_ros import free_port, node_executable, stop_processes, wait_for_master

WARMUP = 300  # fuzz images before the first RSS reading (allocator pools, OpenCV's first calls)
SETTLE = 20   # real scenes sent right before each RSS reading, so both readings see the same state


def rss_mb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


class Fuzzer:
    def __init__(self, rospy):
        from rosgraph_msgs.msg import Log
        from sensor_msgs.msg import Image

        from fastorient.msg import FrameStatistics, Orientation

        self.rospy = rospy
        self.cond = threading.Condition()
        self.replies = {}
        self.stats = None
        self.tracebacks = []
        rospy.Subscriber("orientation", Orientation, self._on_reply, queue_size=100)
        rospy.Subscriber("fastorient_node/statistics", FrameStatistics, self._on_stats, queue_size=10)
        rospy.Subscriber("/rosout", Log, self._on_log, queue_size=100)
        self.pub = rospy.Publisher("image_raw", Image, queue_size=10)

    def _on_reply(self, msg):
        with self.cond:
            self.replies[msg.header.frame_id] = msg.found
            self.cond.notify_all()

    def _on_stats(self, msg):
        with self.cond:
            self.stats = msg
            self.cond.notify_all()

    def _on_log(self, msg):
        if msg.name.endswith("fastorient_node") and ("Traceback" in msg.msg or "bad callback" in msg.msg):
            self.tracebacks.append(msg.msg.splitlines()[0])

    def wait(self, pred, seconds):
        deadline = time.monotonic() + seconds
        with self.cond:
            while not pred():
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self.cond.wait(left)
            return True

    def pid(self):
        import rosgraph
        import rosnode

        uri = rosnode.get_api_uri(rosgraph.Master("/fuzz"), "/fastorient_node")
        return xmlrpc.client.ServerProxy(uri).getPid("/fuzz")[2]

    def send(self, msg, offset, frame_id):
        rospy = self.rospy
        msg.header.frame_id = frame_id
        if offset is None:
            msg.header.stamp = rospy.Time(0)
        else:
            msg.header.stamp = rospy.Time.from_sec(max(0.0, rospy.get_time() + offset))
        self.pub.publish(msg)


def settled_rss(fz, controls, pid):
    """The node's RSS after SETTLE real scenes (the fuzz stream's big frames are gone)."""
    from fuzz_cases import image

    for k in range(SETTLE):
        frame_id = f"settle-{time.monotonic()}-{k}"
        fz.send(image(controls[k % len(controls)]), 0.0, frame_id)
        fz.wait(lambda: frame_id in fz.replies, 5.0)
        fz.replies.pop(frame_id, None)
    return rss_mb(pid)


def run_stream(fz, args, controls, pid):
    from fuzz_cases import make_case, warmup_cases

    # the largest messages first: rospy's receive buffer grows to the largest message once
    for msg in warmup_cases():
        frame_id = f"warmup-{msg.width}x{msg.height}"
        fz.send(msg, 0.0, frame_id)
        fz.wait(lambda: frame_id in fz.replies, 10.0)
        fz.replies.pop(frame_id, None)

    rng = np.random.default_rng(args.seed)
    tally = collections.defaultdict(lambda: collections.Counter())
    found_garbage, unanswered = [], []
    rss = {}
    dropped_expected = 0
    t0 = time.monotonic()
    for i in range(args.n):
        family, msg, expect, offset = make_case(rng, controls)
        frame_id = f"fuzz-{i}"
        if expect == "dropped":
            dropped_expected += 1
            fz.send(msg, offset, frame_id)
            ok = fz.wait(lambda: fz.stats.dropped_stale + fz.stats.dropped_future >= dropped_expected, 5.0)
            tally[family]["dropped" if ok else "not counted"] += 1
            if not ok:
                unanswered.append((i, family, "stamp not counted as dropped"))
        else:
            fz.send(msg, offset, frame_id)
            if not fz.wait(lambda: frame_id in fz.replies, 5.0):
                unanswered.append((i, family, f"{msg.width}x{msg.height} {msg.encoding!r}"))
                tally[family]["unanswered"] += 1
                continue
            found = fz.replies.pop(frame_id)
            tally[family][f"{expect}: {'found' if found else 'not found'}"] += 1
            if found and expect == "garbage":
                found_garbage.append((i, family, f"{msg.width}x{msg.height} {msg.encoding}"))
        if i + 1 == WARMUP:
            rss["warm"] = settled_rss(fz, controls, pid)
        if (i + 1) % 2000 == 0:
            print(f"   {i + 1} sent ({time.monotonic() - t0:.0f} s), node RSS {rss_mb(pid):.1f} MB", flush=True)
    rss["end"] = settled_rss(fz, controls, pid)
    return tally, found_garbage, unanswered, rss, time.monotonic() - t0, dropped_expected


def run_estimate(fz, args, controls, pid):
    """RSS around one estimate of --estimate-frames while real scenes stream, and bad requests."""
    from fuzz_cases import image
    from fastorient.srv import EstimateOrientation

    rospy = fz.rospy
    rospy.wait_for_service("estimate", timeout=10)
    estimate = rospy.ServiceProxy("estimate", EstimateOrientation)
    stop = threading.Event()

    def stream():
        k = 0
        while not stop.is_set():
            frame_id = f"est-{k}"
            fz.send(image(controls[k % len(controls)]), 0.0, frame_id)
            fz.wait(lambda: frame_id in fz.replies, 2.0)
            fz.replies.pop(frame_id, None)
            k += 1

    before = settled_rss(fz, controls, pid)
    thread = threading.Thread(target=stream, daemon=True)
    thread.start()
    t0 = time.monotonic()
    resp = estimate(frames=args.estimate_frames, timeout=max(60.0, args.estimate_frames / 5.0))
    took = time.monotonic() - t0
    stop.set()
    thread.join(5)
    after = settled_rss(fz, controls, pid)
    bad = []
    for frames, timeout in ((15, float("nan")), (15, float("inf")), (15, -1.0), (15, 1e308), (100000, 1.0)):
        r = estimate(frames=frames, timeout=timeout)
        bad.append((frames, timeout, r.success, r.message))
    return before, after, resp, took, bad


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10000, help="images to send")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--estimate-frames", type=int, default=300, help="frames of the estimate request")
    args = ap.parse_args()

    port = free_port()
    os.environ["ROS_MASTER_URI"] = f"http://localhost:{port}"
    os.environ["ROS_HOSTNAME"] = "localhost"
    tmp = tempfile.mkdtemp(prefix="fastorient_fuzz_")
    os.environ["ROS_HOME"] = tmp
    log = open(os.path.join(tmp, "nodes.log"), "w")
    procs = []
    failed = True
    try:
        procs.append(subprocess.Popen(["rosmaster", "--core", "-p", str(port)], stdout=log, stderr=log))
        if not wait_for_master():
            sys.exit(f"no ROS master on port {port} (see {log.name})")
        procs.append(subprocess.Popen([node_executable("fastorient_node"), "__name:=fastorient_node",
                                       "_statistics_period:=0.02"], stdout=log, stderr=log))
        import rospy

        from fuzz_cases import control_frames

        rospy.init_node("fuzz", disable_signals=True)
        fz = Fuzzer(rospy)
        if not fz.wait(lambda: fz.stats is not None and fz.pub.get_num_connections() > 0, 30):
            sys.exit(f"fastorient_node did not come up (see {log.name})")
        pid = fz.pid()
        controls = control_frames()
        print(f"== fuzzing fastorient_node (pid {pid}, master on port {port}) with {args.n} images, seed {args.seed}")
        tally, found_garbage, unanswered, rss, took, n_dropped = run_stream(fz, args, controls, pid)
        alive = procs[1].poll() is None
        print(f"== {args.n} images in {took:.0f} s; per family (expected: outcome):")
        for family in sorted(tally):
            print(f"   {family:<14} " + ", ".join(f"{k} {v}" for k, v in sorted(tally[family].items())))
        s = fz.stats
        print(f"   node ~statistics: received {s.received}, processed {s.processed}, rejected {s.rejected}, "
              f"dropped stale {s.dropped_stale}, dropped future {s.dropped_future}, superseded {s.superseded}, "
              f"found {s.found}")
        est_before, est_after, resp, est_took, bad = run_estimate(fz, args, controls, pid) if alive else (
            math.nan, math.nan, None, 0.0, [])
        crashes = (0 if alive and procs[1].poll() is None else 1) + len(fz.tracebacks)
        growth = rss["end"] - rss["warm"]
        print(f"crashes: {crashes} (node alive: {procs[1].poll() is None}, tracebacks on /rosout: "
              f"{len(fz.tracebacks)}{': ' + fz.tracebacks[0] if fz.tracebacks else ''})   target 0")
        print(f"found=true on garbage: {len(found_garbage)} {found_garbage[:5]}   target 0")
        print(f"unanswered: {len(unanswered)} {unanswered[:5]}")
        print(f"node RSS: {rss['warm']:.1f} MB after {WARMUP} images, {rss['end']:.1f} MB at the end: "
              f"growth {growth:+.1f} MB   target < 10 MB")
        if resp is not None:
            print(f"estimate of {args.estimate_frames} frames ({est_took:.1f} s): success={resp.success} "
                  f"({resp.message}); node RSS {est_before:.1f} -> {est_after:.1f} MB "
                  f"({est_after - est_before:+.1f} MB)")
            for frames, timeout, ok, message in bad:
                print(f"   bad request frames={frames} timeout={timeout!r}: success={ok}: {message}")
        failed = (crashes or found_garbage or unanswered or not growth < 10.0
                  or (resp is not None and not est_after - est_before < 10.0) or any(b[2] for b in bad))
        print("FUZZ: " + ("FAILED" if failed else "all targets met"))
        rospy.signal_shutdown("done")
    finally:
        stop_processes(procs)
        log.close()
        if failed:
            print(f"(node output kept: {log.name})")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
