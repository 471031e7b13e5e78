#!/usr/bin/env python3
"""Benchmark of FastOrient.detect on 640x480 frames (``make bench``; not a test).

Per-frame time of ``detect`` (default improved mode, and the paper mode), side by side in the
same run with a straightforward scikit-image port of the paper's steps (rgb2hsv, threshold_otsu,
remove_small_objects, binary_fill_holes, binary opening/closing, regionprops) and with one
``cv2.cvtColor`` RGB->HSV of the same frames. OpenCV runs single-threaded
(``cv2.setNumThreads(1)``), so every figure is one core.

Targets: detect >= 50x faster than the scikit-image port (issue 2), within 3x one HSV
conversion (issue 14), median under 2 ms.
"""
from __future__ import annotations

import argparse
import math
import time

import cv2
import numpy as np
from scipy import ndimage
from skimage.color import rgb2hsv
from skimage.filters import threshold_otsu
from skimage.measure import label, regionprops
from skimage.morphology import binary_closing, binary_opening, disk, remove_small_objects

from fastorient import FastOrient, Params
from fastorient.vision.synthetic import random_scene, sample_scenes


def skimage_port(rgb: np.ndarray, p: Params):
    """The paper's pipeline written plainly with scikit-image / scipy (the reference speed)."""
    img = rgb.copy()
    n = img.shape[0] * img.shape[1]

    def in_range(lo, hi):
        return np.all((img >= lo) & (img <= hi), axis=2)

    dark = in_range(*p.black_range) | in_range(*p.dark_gray_range)
    paint = in_range(*p.white_range)
    if dark.sum() <= p.dark_count_fraction * n:
        paint |= in_range(*p.paint_black_range) | in_range(*p.paint_gray_range)
    img[paint] = p.paint_colour
    hsv = rgb2hsv(img)
    s, v = hsv[..., 1], hsv[..., 2]
    mask = (s > threshold_otsu(s)) & (v > threshold_otsu(v))
    mask = remove_small_objects(mask, min_size=int(p.min_area_fraction * n), connectivity=2)
    mask = ndimage.binary_fill_holes(mask)
    mask = binary_closing(binary_opening(mask, disk(p.open_kernel // 2)), disk(p.close_kernel // 2))
    props = regionprops(label(mask, connectivity=2))
    if not props:
        return None
    cy, cx = (img.shape[0] - 1) / 2, (img.shape[1] - 1) / 2
    target = min(props, key=lambda r: (r.centroid[0] - cy) ** 2 + (r.centroid[1] - cx) ** 2)
    return math.remainder(target.orientation + math.pi / 2, math.pi)


def timed(fn, frames, repeats):
    times = []
    for _ in range(repeats):
        for f in frames:
            t0 = time.perf_counter()
            fn(f)
            times.append(time.perf_counter() - t0)
    return np.array(times) * 1e3


def hard_frames(cache: str, improved: FastOrient) -> None:
    """detect and one HSV conversion, interleaved, on every frame of a holdout cache (the
    hard cases: their slower steps, the outline and the flood completions, run there)."""
    from fastorient.eval.holdout.cache import load_cache
    t_imp, t_hsv = [], []
    for case in load_cache(cache):
        t_hsv.append(timed(lambda x: cv2.cvtColor(x, cv2.COLOR_RGB2HSV), [case.rgb], 1)[0])
        t_imp.append(timed(improved.detect, [case.rgb], 1)[0])
    if not t_imp:
        print(f"  no frames in {cache}")
        return
    t_imp, t_hsv = np.array(t_imp), np.array(t_hsv)
    print(f"  hard frames of {cache} (n={len(t_imp)}): detect median {np.median(t_imp):.3f} ms, "
          f"p95 {np.percentile(t_imp, 95):.3f} ms, max {np.max(t_imp):.3f} ms; HSV median "
          f"{np.median(t_hsv):.3f} ms; ratio {np.median(t_imp) / np.median(t_hsv):.2f}x")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=24, help="generated frames")
    ap.add_argument("--repeats", type=int, default=20, help="passes over the frames (fast paths)")
    ap.add_argument("--skimage-frames", type=int, default=8, help="frames for the slow port")
    ap.add_argument("--cache", default=None,
                    help="a `make holdout` cache directory: also time detect on its hard frames")
    args = ap.parse_args(argv)
    cv2.setNumThreads(1)
    frames = [s.rgb for s in sample_scenes()]
    frames += [random_scene(900 + i).rgb for i in range(max(0, args.frames - len(frames)))]
    frames = frames[:args.frames]
    improved, paper = FastOrient(), FastOrient(Params(mode="paper"))
    for f in frames[:4]:  # warm up
        improved.detect(f), paper.detect(f)
    # interleaved, frame by frame, so that load from other processes hits every method alike
    t_imp, t_pap, t_hsv = [], [], []
    for rep in range(args.repeats):
        for f in frames:
            t_hsv.append(timed(lambda x: cv2.cvtColor(x, cv2.COLOR_RGB2HSV), [f], 1)[0])
            t_imp.append(timed(improved.detect, [f], 1)[0])
            if rep % 4 == 0:
                t_pap.append(timed(paper.detect, [f], 1)[0])
    t_sk = []
    for f in frames[:args.skimage_frames]:
        t_sk.append(timed(lambda x: skimage_port(x, paper.params), [f], 1)[0])
        t_hsv.append(timed(lambda x: cv2.cvtColor(x, cv2.COLOR_RGB2HSV), [f], 1)[0])
        t_imp.append(timed(improved.detect, [f], 1)[0])
    t_imp, t_pap, t_hsv, t_sk = map(np.array, (t_imp, t_pap, t_hsv, t_sk))

    def row(name, t):
        print(f"  {name:<36} median {np.median(t):8.3f} ms   p95 {np.percentile(t, 95):8.3f} ms"
              f"   (n={len(t)})")

    print(f"FastOrient detect benchmark: {len(frames)} generated 640x480 RGB frames, "
          f"cv2.setNumThreads(1) (one core), OpenCV {cv2.__version__}")
    row("detect (improved, default)", t_imp)
    row("detect (paper mode, full resolution)", t_pap)
    row("cv2.cvtColor RGB->HSV", t_hsv)
    row("scikit-image port of the paper", t_sk)
    med_imp, med_sk, med_hsv = np.median(t_imp), np.median(t_sk), np.median(t_hsv)
    print(f"  ratio scikit-image port / detect        {med_sk / med_imp:7.1f}x   (target >= 50x)")
    print(f"  ratio detect / one HSV conversion       {med_imp / med_hsv:7.2f}x   (target <= 3x)")
    print(f"  ratio scikit-image port / paper detect  {med_sk / np.median(t_pap):7.1f}x")
    print(f"  detect median {med_imp:.3f} ms             (target < 2 ms)")
    if args.cache:
        hard_frames(args.cache, improved)
    # the port and the paper mode implement the same steps: their angles should agree
    agree = []
    for f in frames[:args.skimage_frames]:
        a, d = skimage_port(f, paper.params), paper.detect(f)
        if a is not None and d.found:
            agree.append(abs(math.degrees(math.remainder(a - d.object_angle, math.pi))))
    if agree:
        print(f"  paper mode vs scikit-image port: {len(agree)} frames found by both, angle "
              f"difference median {np.median(agree):.2f} deg, max {np.max(agree):.2f} deg")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
