"""Benchmark (not a test): camera_node -> fastorient_node at 640x480 and 60 Hz (``make bench-ros``).

Starts its own roscore on a free port, a folder of synthetic 640x480 scenes
(fastorient.vision.synthetic) played by camera_node at ``--rate`` (60 Hz, the PS3 Eye's mode)
and fastorient_node with its defaults, then listens for ``--duration`` seconds (30) after a
warm-up and prints:

- latency from the capture stamp (image header) to the orientation's arrival here, median, p95
  and max, also per 5 s window (a growing window median would be a backlog);
- frames published (camera_info messages, one per image) vs processed (orientation messages)
  vs dropped as stale and superseded (fastorient_node's ~statistics);
- the library's own per-frame ``FastOrient.detect`` time on the same frames in this process,
  and the node's (from ~statistics), so the ROS overhead is latency minus detect time.

Run inside the devel space (the Makefile's target sources it):
    python bench/bench_ros.py [--duration 30] [--rate 60] [--frames 60] [--port 11390]
"""
import argparse
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

import cv2
import numpy as np


def free_port():
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def write_scenes(folder, n):
    """n synthetic 640x480 frames (the library's generator); returns them as RGB arrays."""
    from fastorient.vision.synthetic import random_scene

    frames = []
    for i in range(n):
        rgb = random_scene(1000 + i, shape=(480, 640)).rgb
        cv2.imwrite(os.path.join(folder, f"scene_{i:03d}.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        frames.append(rgb)
    return frames


def library_time(frames, repeats=3):
    """Per-frame FastOrient.detect time [s] on these frames in this process (median, p95)."""
    from fastorient import FastOrient

    fo = FastOrient()
    for f in frames[:5]:
        fo.detect(f)
    times = []
    for _ in range(repeats):
        for f in frames:
            t0 = time.perf_counter()
            fo.detect(f)
            times.append(time.perf_counter() - t0)
    return float(np.median(times)), float(np.percentile(times, 95))


def node_executable(name):
    """The devel-space relay of a fastorient node (not `rosrun`, which can be ambiguous when
    the catkin workspace lies inside the package folder)."""
    out = subprocess.run(["catkin_find", "--without-underlays", "--libexec", "fastorient"],
                         capture_output=True, text=True, check=True).stdout.split()
    for folder in out:
        path = os.path.join(folder, name)
        if os.access(path, os.X_OK):
            return path
    sys.exit(f"{name} not found in the devel space: run `make build` and source its setup.bash")


def stop_processes(procs, timeout: float = 15.0) -> None:
    """Stop child processes, last started first: SIGINT (roslaunch and rospy shut down
    cleanly), then a kill for any still running after ``timeout`` seconds."""
    for p in reversed(procs):
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in reversed(procs):
        try:
            p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.kill()


def wait_for_master(timeout=20.0):
    import rosgraph

    deadline = time.time() + timeout
    while time.time() < deadline:
        if rosgraph.is_master_online():
            return True
        time.sleep(0.2)
    return False


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=30.0, help="measured seconds")
    ap.add_argument("--warmup", type=float, default=3.0, help="seconds ignored at the start")
    ap.add_argument("--rate", type=float, default=60.0, help="camera rate [Hz]")
    ap.add_argument("--frames", type=int, default=60, help="distinct scenes in the folder")
    ap.add_argument("--port", type=int, default=0, help="roscore port (default: a free one)")
    ap.add_argument("--encoding", default="rgb8", choices=("rgb8", "bgr8"))
    args = ap.parse_args()

    port = args.port or free_port()
    os.environ["ROS_MASTER_URI"] = f"http://localhost:{port}"
    os.environ.setdefault("ROS_HOSTNAME", "localhost")
    tmp = tempfile.mkdtemp(prefix="fastorient_bench_ros_")
    procs = []
    ok = False
    try:
        print(f"== writing {args.frames} synthetic 640x480 scenes to {tmp}")
        frames = write_scenes(tmp, args.frames)
        lib_med, lib_p95 = library_time(frames)
        print(f"== library FastOrient.detect in this process: median {lib_med * 1e3:.2f} ms, "
              f"p95 {lib_p95 * 1e3:.2f} ms")

        log = open(os.path.join(tmp, "nodes.log"), "w")
        procs.append(subprocess.Popen(["roscore", "-p", str(port)], stdout=log, stderr=log))
        if not wait_for_master():
            sys.exit(f"roscore on port {port} did not come up (see {log.name})")
        procs.append(subprocess.Popen([node_executable("fastorient_node")], stdout=log, stderr=log))
        procs.append(subprocess.Popen([node_executable("camera_node"), f"_source:={tmp}",
                                       f"_rate:={args.rate}", f"_encoding:={args.encoding}"],
                                      stdout=log, stderr=log))

        import rospy
        from sensor_msgs.msg import CameraInfo

        from fastorient.msg import FrameStatistics, Orientation

        rospy.init_node("bench_ros", disable_signals=True)
        lock = threading.Lock()
        state = {"measuring": False, "t0": None, "published": 0, "lat": [], "stats": [], "found": 0}

        def on_info(_msg):
            with lock:
                if state["measuring"]:
                    state["published"] += 1

        def on_orientation(msg):
            now = rospy.Time.now()
            with lock:
                if state["measuring"]:
                    state["lat"].append((time.time() - state["t0"], (now - msg.header.stamp).to_sec()))
                    state["found"] += int(msg.found)

        def on_stats(msg):
            with lock:
                state["stats"].append(msg)

        rospy.Subscriber("camera_info", CameraInfo, on_info, queue_size=100)
        rospy.Subscriber("orientation", Orientation, on_orientation, queue_size=100)
        rospy.Subscriber("fastorient_node/statistics", FrameStatistics, on_stats, queue_size=10)

        deadline = time.time() + 30
        while time.time() < deadline and not state["stats"]:
            time.sleep(0.1)
        if not state["stats"]:
            sys.exit(f"fastorient_node published no statistics (see {log.name})")
        time.sleep(args.warmup)
        with lock:
            state["measuring"], state["t0"] = True, time.time()
            t_start = rospy.Time.now()
        print(f"== measuring camera_node ({args.rate:.0f} Hz, {args.encoding}) -> fastorient_node "
              f"for {args.duration:.0f} s (roscore on port {port})")
        time.sleep(args.duration)
        with lock:
            state["measuring"] = False
            t_end = rospy.Time.now()
        time.sleep(1.5)  # one more statistics message
        with lock:
            inside = [s for s in state["stats"] if t_start <= s.header.stamp <= t_end]
            start_stats, end_stats = inside[0], inside[-1]
            lat = list(state["lat"])
            published = state["published"]
            found = state["found"]

        def delta(field):
            return getattr(end_stats, field) - getattr(start_stats, field)

        if not lat:
            sys.exit("no orientation received")
        t, l = np.array(lat).T
        med, p95, mx = np.median(l), np.percentile(l, 95), np.max(l)
        print(f"frames published by camera_node:   {published} ({published / args.duration:.1f} Hz)")
        print(f"orientations received (processed): {len(l)} ({len(l) / args.duration:.1f} Hz), "
              f"target found in {found}")
        span = (end_stats.header.stamp - start_stats.header.stamp).to_sec()
        print(f"node statistics over {span:.1f} s of it: received {delta('received')}, processed "
              f"{delta('processed')}, dropped stale {delta('dropped_stale')}, superseded "
              f"{delta('superseded')}, rejected {delta('rejected')}")
        print(f"latency capture stamp -> orientation here: median {med * 1e3:.2f} ms, "
              f"p95 {p95 * 1e3:.2f} ms, max {mx * 1e3:.2f} ms")
        windows = []
        for w0 in np.arange(0, args.duration, 5.0):
            sel = l[(t >= w0) & (t < w0 + 5.0)]
            if sel.size:
                windows.append(f"{np.median(sel) * 1e3:.1f}")
        print(f"latency median per 5 s window [ms]: {' '.join(windows)}")
        node_detect = [s.detect_time_mean for s in state["stats"] if s.detect_time_mean > 0]
        node_med = float(np.median(node_detect)) if node_detect else float("nan")
        print(f"FastOrient.detect per frame: library here {lib_med * 1e3:.2f} ms (p95 "
              f"{lib_p95 * 1e3:.2f}), inside the node {node_med * 1e3:.2f} ms (mean per second)")
        print(f"ROS overhead vs the node's own detect time: {(med - node_med) * 1e3:.2f} ms "
              "(the library figure above is from another process and suffers more from load)")
        print(f"ROS overhead: median latency - library median = {(med - lib_med) * 1e3:.2f} ms "
              f"(target <= 5 ms); backlog: {'none' if delta('dropped_stale') == 0 and mx < 0.5 else 'YES'} "
              f"(stale drops {delta('dropped_stale')}, max latency {mx * 1e3:.1f} ms)")
        rospy.signal_shutdown("done")
        ok = True
    finally:
        stop_processes(procs)
        if ok:
            shutil.rmtree(tmp, ignore_errors=True)  # kept on failure: nodes.log says why


if __name__ == "__main__":
    main()
