"""The ORIENT overlay (issue 14, item 5): each picture shows the outline detected on that very frame.

A look that ORIENT gives up (the object too long to fit, or not found: it backs off and looks
again) is not the supervisor's ``estimate``; so ``make demo``'s ``wrist_1_orient.png`` draws the
decisive look's detection on the decisive look's frame, not on a frame from nearer, where the
outline sat inside the banana.
"""
import math

import cv2
import numpy as np
import pytest

from fastorient import FastOrient
from fastorient.control.intrinsics import Intrinsics
from fastorient.control.supervisor import (MOTION_KINDS, CommandKind, GraspSupervisor, Observation, Stage,
                                           SupervisorConfig)
from fastorient.vision.overlay import OUTLINE, draw_overlay

W, H, F = 640, 480, 520.0
INTR = Intrinsics(F, F, (W - 1) / 2, (H - 1) / 2, W, H)
DOWN = np.column_stack([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])  # optical frame looking down


def ellipse_frame(depth, semi=(0.09, 0.025), angle_deg=20.0):
    """A red ellipse on beige, seen face-on from ``depth`` (m) by the pinhole camera above."""
    img = np.full((H, W, 3), (205, 185, 150), np.uint8)
    axes = (2 * F * semi[0] / depth, 2 * F * semi[1] / depth)
    cv2.ellipse(img, (((W - 1) / 2, (H - 1) / 2), axes, -angle_deg), (200, 30, 30), -1)
    return img


def outline_share_on_edge(overlay, mask, tolerance=3):
    """Share of the overlay's outline pixels (exactly OUTLINE) within ``tolerance`` px of ``mask``'s edge."""
    drawn = np.all(overlay == np.array(OUTLINE, np.uint8), axis=2)
    assert drawn.sum() > 50, "no outline drawn"
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    edge = np.zeros(mask.shape, np.uint8)
    cv2.drawContours(edge, contours, -1, 1, 1)
    near = cv2.dilate(edge, np.ones((2 * tolerance + 1, 2 * tolerance + 1), np.uint8)) > 0
    return float((drawn & near).sum()) / float(drawn.sum())


def test_each_overlay_has_its_own_frames_outline():
    """Two frames of one object from 20 and 30 cm: frame k's overlay outlines frame k's mask."""
    frames = [ellipse_frame(0.20), ellipse_frame(0.30)]
    est = FastOrient().estimate(frames)
    assert est.n_found == 2
    for k, (frame, det) in enumerate(zip(frames, est.detections)):
        other = est.detections[1 - k]
        img = draw_overlay(frame, det)
        assert outline_share_on_edge(img, det.mask) > 0.95
        assert outline_share_on_edge(img, other.mask) < 0.3  # the sizes differ: the check tells them apart
        # the outline is on the frame's own object edge
        assert outline_share_on_edge(img, np.any(frame != frame[0, 0], axis=2)) > 0.95


def test_a_look_given_up_for_one_from_farther_back_is_not_the_estimate():
    """The supervisor's ``estimate`` is the look it decides on: None while it backs off to look
    again, then the detections of the frames it took after backing off."""
    world = {"depth": 0.20, "t": 0.0, "seq": 0, "done": -1}
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    sup.start(0.0)
    seen, backed_off, during_backoff = [], None, []
    for _ in range(200):
        world["seq"] += 1
        rgb = ellipse_frame(world["depth"])
        obs = Observation(t=world["t"], rgb=rgb, frame_seq=world["seq"], frame_stamp=world["t"], intrinsics=INTR,
                          wrist_angle=0.3, joint_positions=(0, -1.5, -1.5, -1.5, 1.57, 0.3),
                          camera_position=np.array([0.0, 0.0, world["depth"] + 0.02]), camera_rotation=DOWN,
                          surface_z=0.0, done_seq=world["done"])
        seen.append(rgb)
        cmd = sup.update(obs)
        if cmd.kind == CommandKind.BACKOFF:
            backed_off = len(seen)
            world["depth"] = float(cmd.position[2]) - 0.02   # 470 px long at 20 cm, 310 px at 30 cm
        if backed_off is not None and sup.stage == Stage.ORIENT and sup._sub == "backing off":
            during_backoff.append(sup.estimate)
        if cmd.kind in MOTION_KINDS:
            world["done"] = cmd.seq
        world["t"] += 0.1
        if sup.stage != Stage.ORIENT:
            break
    assert backed_off is not None, "the near look should have been too long to fit"
    assert during_backoff and all(e is None for e in during_backoff)
    est = sup.estimate
    assert est is not None and est.n_frames == 15 and est.n_found == 15
    far = ellipse_frame(world["depth"])
    mask = FastOrient().detect(far).mask
    for det in est.detections:   # every detection is of a frame from 30 cm
        assert (det.mask != mask).sum() < 0.02 * mask.sum()


def test_demo_orient_picture_outlines_the_frame_it_is_drawn_on(tmp_path, monkeypatch):
    """``make demo``'s scene (banana, beige, top, seed 0): the near look is too long to fit, the
    camera backs off and looks again; wrist_1_orient.png draws a detection on its own frame."""
    pytest.importorskip("pybullet")
    import fastorient.eval.trial as trial

    looks = []       # the estimate of every look (the supervisor detects frame by frame, then
    frame_of = {}    # combines); id of a detection -> the frame it was detected in
    detect, combine = FastOrient.detect, FastOrient.combine

    def recording_detect(self, rgb, search_mask=None):
        det = detect(self, rgb, search_mask)
        frame_of[id(det)] = rgb
        return det

    def recording_combine(self, detections):
        est = combine(self, detections)
        looks.append(est)
        return est
    monkeypatch.setattr(FastOrient, "detect", recording_detect)
    monkeypatch.setattr(FastOrient, "combine", recording_combine)
    drawn = []

    def recording_overlay(rgb, detection):
        drawn.append((rgb, detection))
        return draw_overlay(rgb, detection)
    monkeypatch.setattr(trial, "draw_overlay", recording_overlay)

    r = trial.run_trial("banana", "beige", "top", seed=0, out_dir=tmp_path)
    assert r.n_found == 15
    assert len(looks) >= 2, "the scene should make ORIENT look twice (the case of the issue)"
    orient_det = looks[-1].detections[-1]
    rgb = next(rgb for rgb, det in drawn if det is orient_det)
    # the frame the picture is drawn on is the one that detection came from ...
    assert np.array_equal(rgb, frame_of[id(orient_det)])
    # ... and the written picture's outline lies on that frame's own target edge
    picture = cv2.cvtColor(cv2.imread(str(tmp_path / "wrist_1_orient.png")), cv2.COLOR_BGR2RGB)
    assert outline_share_on_edge(picture, orient_det.mask) > 0.9
    for est in looks:   # wherever the picture's frame came from, it is its own detection
        for det in est.detections:
            if np.array_equal(frame_of[id(det)], rgb):
                assert outline_share_on_edge(picture, det.mask) > 0.9
    assert math.isfinite(r.estimated_object_angle_deg)
