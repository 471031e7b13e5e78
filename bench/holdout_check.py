#!/usr/bin/env python3
"""Held-out generalisation check of FastOrient (issue 2, "Checked by"; a script, not a test).

Frames the project's generator never makes: objects of OTHER shapes (spoon, bottle, hammer,
wrench, key, triangle, L-bracket, remote, cross, crescent, comb) on textured floors defined only
here (tiles, parquet, carpet, marble, terrazzo, concrete), at random angles, seen from above and
from 60 degrees to the surface (the paper's "angulated approach": the camera tilted 30 degrees
from the vertical, a perspective warp of the top view). The truth is the second-moment
orientation of the object's projected footprint in the image. It prints the fraction of the
elongated cases (truth elongation >= 1.5) whose orientation is within 10 degrees, per view,
floor and shape, for the improved and the paper mode.

    python bench/holdout_check.py [--n 400] [--seed 12345] [--save DIR] [--target-net ONNX]
"""
from __future__ import annotations

import argparse
import collections
import math
import os

import cv2
import numpy as np

from fastorient import FastOrient, Params
from fastorient.cli.net_option import add_target_net_option, use_target_net_option
from fastorient.vision.axial import axial_difference
from fastorient.vision.synthetic import ObjectSpec, mask_orientation, render
from fastorient.vision.target_net import describe_network

W, H = 640, 480
FOCAL = 500.0           # pixels; about 65 degrees horizontal field of view
TILT = math.radians(30)  # camera axis 60 degrees from the surface
ELONGATED = 1.5
TOLERANCE = 10.0


# ------------------------------------------------------------------ floors (only here)
def smooth(rng, shape, scale):
    h, w = shape
    c = rng.standard_normal((max(2, int(h / scale) + 2), max(2, int(w / scale) + 2)))
    return cv2.resize(c.astype(np.float32), (w, h), interpolation=cv2.INTER_CUBIC)


def floor(name, rng, shape):
    h, w = shape
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    if name == "tiles":
        size = rng.uniform(50, 90)
        a, b = rng.uniform(120, 230, 3), rng.uniform(120, 230, 3)
        th = rng.uniform(0, math.pi / 2)
        u = (xx * math.cos(th) + yy * math.sin(th)) / size
        v = (-xx * math.sin(th) + yy * math.cos(th)) / size
        checker = ((np.floor(u) + np.floor(v)) % 2)[..., None]
        img = a * checker + b * (1 - checker)
        grout = ((np.abs(u - np.round(u)) < 0.03) | (np.abs(v - np.round(v)) < 0.03))[..., None]
        img = np.where(grout, np.full(3, 90.0), img)
    elif name == "parquet":
        base = np.array([190, 140, 95]) * rng.uniform(0.8, 1.1)
        plank = rng.uniform(30, 50)
        th = rng.uniform(0, math.pi)
        v = (-xx * math.sin(th) + yy * math.cos(th)) / plank
        shade = 0.85 + 0.15 * np.sin(np.floor(v) * 12.9898 % 6.28)
        grain = 1 - 0.08 * (np.sin((xx * math.cos(th) + yy * math.sin(th)) / 3
                                   + smooth(rng, shape, 20) * 4) > 0.6)
        img = base * (shade * grain)[..., None]
    elif name == "carpet":
        base = rng.uniform(60, 200, 3)
        img = base * (1 + 0.12 * rng.standard_normal((h, w, 1))) * (
            1 + 0.05 * smooth(rng, shape, 6))[..., None]
    elif name == "marble":
        base = np.array([225, 222, 215]) * rng.uniform(0.9, 1.0)
        veins = np.abs(np.sin((xx + yy) / 40 + smooth(rng, shape, 50) * 3))
        img = base * (1 - 0.25 * (veins < 0.08))[..., None] * (
            1 - 0.04 * smooth(rng, shape, 15))[..., None]
    elif name == "terrazzo":
        img = np.broadcast_to(rng.uniform(150, 210, 3), (h, w, 3)).astype(np.float32).copy()
        for _ in range(int(h * w / 400)):
            c = (int(rng.integers(w)), int(rng.integers(h)))
            cv2.circle(img, c, int(rng.integers(1, 4)), tuple(float(x) for x in rng.uniform(40, 240, 3)), -1)
    elif name == "concrete":
        base = rng.uniform(110, 170) * np.array([1.0, 1.0, 0.97])
        img = base * (1 + 0.06 * smooth(rng, shape, 30) + 0.04 * smooth(rng, shape, 3))[..., None]
    else:
        raise ValueError(name)
    return np.clip(img, 0, 255).astype(np.float32)


FLOORS = ("tiles", "parquet", "carpet", "marble", "terrazzo", "concrete")


# ------------------------------------------------------------------ shapes (only here)
def ell(a, b, du=0.0, dv=0.0, n=48):
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    return np.stack([du + a * np.cos(t), dv + b * np.sin(t)], 1)


def box(u0, u1, v0, v1):
    return np.array([[u0, v0], [u1, v0], [u1, v1], [u0, v1]], float)


def shape(name, size, rng):
    s = size
    if name == "spoon":
        return [ell(s * 0.16, s * 0.11, du=s * 0.34), box(-s / 2, s * 0.2, -s * 0.03, s * 0.03)]
    if name == "bottle":
        return [box(-s / 2, s * 0.2, -s * 0.13, s * 0.13), box(s * 0.2, s / 2, -s * 0.05, s * 0.05)]
    if name == "hammer":
        return [box(-s / 2, s * 0.38, -s * 0.035, s * 0.035), box(s * 0.38, s / 2, -s * 0.16, s * 0.16)]
    if name == "wrench":
        return [box(-s * 0.4, s * 0.4, -s * 0.045, s * 0.045), ell(s * 0.1, s * 0.1, du=-s * 0.4),
                ell(s * 0.1, s * 0.1, du=s * 0.4)]
    if name == "key":
        return [ell(s * 0.15, s * 0.15, du=-s * 0.35), box(-s * 0.25, s / 2, -s * 0.04, s * 0.04),
                box(s * 0.3, s * 0.42, 0, s * 0.1)]
    if name == "triangle":
        return [np.array([[-s / 2, -s * 0.18], [-s / 2, s * 0.18], [s / 2, 0]], float)]
    if name == "bracket":
        return [box(-s / 2, s / 2, -s * 0.06, s * 0.06), box(-s / 2, -s * 0.35, -s * 0.06, s * 0.3)]
    if name == "remote":
        return [box(-s / 2, s / 2, -s * 0.12, s * 0.12), ell(s * 0.07, s * 0.14, du=s * 0.3)]
    if name == "cross":
        return [box(-s / 2, s / 2, -s * 0.05, s * 0.05), box(-s * 0.2, -s * 0.08, -s * 0.2, s * 0.2)]
    if name == "crescent":
        t = np.linspace(-1.2, 1.2, 30)
        outer = np.stack([s / 2 * np.sin(t), s * 0.35 * np.cos(t)], 1)
        inner = np.stack([s / 2 * 0.9 * np.sin(t), s * 0.35 * np.cos(t) - s * 0.12], 1)[::-1]
        pts = np.concatenate([outer, inner])
        return [pts - pts.mean(0)]
    if name == "comb":
        parts = [box(-s / 2, s / 2, -s * 0.1, -s * 0.02)]
        for u in np.linspace(-s * 0.45, s * 0.45, 12):
            parts.append(box(u - s * 0.012, u + s * 0.012, -s * 0.03, s * 0.1))
        return parts
    raise ValueError(name)


SHAPES = ("spoon", "bottle", "hammer", "wrench", "key", "triangle", "bracket", "remote", "cross",
          "crescent", "comb")
PALETTE = ((220, 30, 30), (30, 60, 220), (20, 170, 80), (240, 210, 20), (250, 130, 0),
           (150, 40, 180), (0, 170, 190), (40, 40, 40), (235, 235, 235), (120, 120, 120))


# ------------------------------------------------------------------ views
def tilt_homography():
    """Top view -> image of a camera tilted by TILT about its x axis (a pure rotation, K R K^-1).

    Returns the homography and the top-view canvas size that holds every point the tilted
    camera sees, so the warp never samples outside the rendered floor.
    """
    k_out = np.array([[FOCAL, 0, W / 2], [0, FOCAL, H / 2], [0, 0, 1]])
    c, s = math.cos(TILT), math.sin(TILT)
    rot = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    k_in = np.array([[FOCAL, 0, 0], [0, FOCAL, 0], [0, 0, 1]])
    hom = k_out @ rot @ np.linalg.inv(k_in)
    corners = np.array([[0, 0, 1], [W, 0, 1], [0, H, 1], [W, H, 1]], float).T
    pre = np.linalg.inv(hom) @ corners
    pre = pre[:2] / pre[2]
    lo, hi = pre.min(axis=1) - 20, pre.max(axis=1) + 20
    shift = np.array([[1, 0, lo[0]], [0, 1, lo[1]], [0, 0, 1]])
    size = (int(math.ceil(hi[0] - lo[0])), int(math.ceil(hi[1] - lo[1])))
    return hom @ shift, size


def make_case(rng, view):
    fl = FLOORS[int(rng.integers(len(FLOORS)))]
    name = SHAPES[int(rng.integers(len(SHAPES)))]
    size = rng.uniform(150, 240)
    angle = float(rng.uniform(-math.pi / 2, math.pi / 2))
    colour = tuple(int(c) for c in PALETTE[int(rng.integers(len(PALETTE)))])
    cw, ch = W, H
    hom = None
    centre = (W / 2 + rng.uniform(-25, 25), H / 2 + rng.uniform(-25, 25))
    if view == "60deg":
        hom, (cw, ch) = tilt_homography()
        p = np.linalg.inv(hom) @ np.array([centre[0], centre[1], 1.0])
        centre = (p[0] / p[2], p[1] / p[2])
    spec = ObjectSpec(name, centre, angle, [(pts, colour) for pts in shape(name, size, rng)],
                      shadow=rng.uniform(0.2, 0.4) if rng.random() < 0.5 else 0.0,
                      shadow_offset=tuple(rng.uniform(5, 14, 2)))
    rgb, masks = render([spec], floor(fl, rng, (ch, cw)), rng, noise=rng.uniform(1, 4))
    mask = masks[0]
    if hom is not None:
        rgb = cv2.warpPerspective(rgb, hom, (W, H), flags=cv2.INTER_LINEAR,
                                  borderMode=cv2.BORDER_REPLICATE)
        mask = cv2.warpPerspective(mask.astype(np.uint8) * 255, hom, (W, H),
                                   flags=cv2.INTER_LINEAR) > 127
    truth, elongation = mask_orientation(mask) if mask.any() else (math.nan, 0.0)
    return rgb, mask, truth, elongation, fl, name, colour


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=400, help="frames per view")
    ap.add_argument("--seed", type=int, default=12345)
    ap.add_argument("--save", metavar="DIR", help="write the first frames and overlays here")
    add_target_net_option(ap)
    args = ap.parse_args(argv)
    use_target_net_option(ap, args)
    modes = {"improved": FastOrient(), "paper": FastOrient(Params(mode="paper"))}
    ok = {m: collections.defaultdict(list) for m in modes}
    n_round = 0
    rng = np.random.default_rng(args.seed)
    for view in ("top", "60deg"):
        for i in range(args.n):
            rgb, mask, truth, elongation, fl, name, colour = make_case(rng, view)
            tone = "colour:gray" if len(set(colour)) == 1 else "colour:chromatic"
            if elongation < ELONGATED:
                n_round += 1
                continue
            for m, fo in modes.items():
                det = fo.detect(rgb)
                good = det.found and abs(math.degrees(axial_difference(det.object_angle, truth))) <= TOLERANCE
                for key in ("all", view, "floor:" + fl, "shape:" + name, tone):
                    ok[m][key].append(good)
            if args.save and i < 12:
                from fastorient.vision.overlay import draw_overlay
                os.makedirs(args.save, exist_ok=True)
                out = draw_overlay(rgb, modes["improved"].detect(rgb))
                cv2.imwrite(os.path.join(args.save, f"{view}_{i:02d}.png"),
                            cv2.cvtColor(np.hstack([rgb, out]), cv2.COLOR_RGB2BGR))
    print(f"held-out check: {args.n} frames per view (top, 60 deg), seed {args.seed}; "
          f"{n_round} not elongated (< {ELONGATED}) skipped; within {TOLERANCE:.0f} deg of truth:")
    print(f"  the learned target's network: {describe_network()}")
    keys = ["all", "top", "60deg"] + sorted(k for k in ok["improved"] if ":" in k)
    keys[3:] = sorted(keys[3:], key=lambda k: (not k.startswith("colour"), k))
    for key in keys:
        imp, pap = ok["improved"][key], ok["paper"][key]
        print(f"  {key:<18} n={len(imp):4d}   improved {100 * np.mean(imp):5.1f}%   "
              f"paper {100 * np.mean(pap):5.1f}%")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
