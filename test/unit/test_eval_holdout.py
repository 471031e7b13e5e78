"""The hard-case sets of fastorient.eval.holdout: scoring rules, cache, pools, seeds, a render."""
from __future__ import annotations

import math
import os

import numpy as np
import pytest

from fastorient.eval.holdout import score as S
from fastorient.eval.holdout.cache import append_index, load_cache, save_case
from fastorient.eval.holdout.render import Case, truth_meta
from fastorient.eval.holdout.scenes import CLASSES, make_scene
from fastorient.eval.holdout.sources import all_mesh_sources, all_texture_sources


def _rect(h=480, w=640, x0=200, x1=440, y0=200, y1=260):
    m = np.zeros((h, w), bool)
    m[y0:y1, x0:x1] = True
    return m


def test_scoring_rules_on_hand_made_masks():
    target = _rect()
    other = _rect(x0=440, x1=600)
    truth = truth_meta(target)
    assert truth["elongated"] and abs(truth["angle"]) < 1e-6
    hit = S.score_masks(True, target, math.radians(8), target, other, truth)
    assert hit["category"] == "complete" and hit["detected"] and hit["within10"]
    off = S.score_masks(True, target, math.radians(12), target, other, truth)
    assert off["detected"] and not off["within10"]
    assert abs(off["error_deg"] - 12) < 1e-6
    # the union of two touching objects: IoU 0.6 but 40% of it is the other object -> still
    # "complete" by IoU; a union where the target is the minority is "incorrect"
    union = target | other
    big_other = _rect(x0=300, x1=640, y0=100, y1=400)
    wrong = S.score_masks(True, target | big_other, 0.0, target, big_other, truth)
    assert wrong["category"] == "incorrect" and not wrong["detected"]
    assert S.score_masks(True, union, 0.0, target, other, truth)["precision"] == pytest.approx(0.6)
    part = S.score_masks(True, _rect(x0=200, x1=280), 0.0, target, other, truth)
    assert part["category"] == "partial" and not part["detected"]
    none = S.score_masks(False, None, float("nan"), target, other, truth)
    assert none["category"] == "none" and not none["within10"]
    # an axis near the vertical wraps: 89 and -89 degrees are 2 apart
    vmask = _rect(x0=300, x1=340, y0=100, y1=400)
    vert = truth_meta(vmask)
    r = S.score_masks(True, vmask, math.radians(-89), vmask, other, vert)
    assert r["within10"] and r["error_deg"] == pytest.approx(1.0, abs=1e-6)


def test_summary_totals_leave_out_informational_classes():
    row = {"found": True, "detected": True, "elongated": True, "within10": True,
           "category": "complete", "error_deg": 1.0}
    miss = dict(row, detected=False, within10=False, category="none", found=False, error_deg=None)
    res = [({"cls": "metallic"}, {"improved": row}), ({"cls": "metallic"}, {"improved": miss}),
           ({"cls": "covers_view"}, {"improved": miss})]
    s = S.summarise(res, informational=("covers_view",))["improved"]
    assert s["metallic"]["detected_pct"] == 50 and s["total"]["n"] == 2
    assert "covers_view" in S.table({"improved": s}, ["metallic", "covers_view"], ("covers_view",))


def test_in_the_paper_terms_a_part_on_the_axis_counts_and_a_union_does_not():
    target = _rect()
    other = _rect(x0=440, x1=640, y0=100, y1=400)
    truth = truth_meta(target)
    rows = [S.score_masks(True, _rect(x0=200, x1=280), math.radians(5), target, other, truth),
            S.score_masks(True, _rect(x0=200, x1=280), math.radians(15), target, other, truth),
            S.score_masks(True, target | other, 0.0, target, other, truth),
            S.score_masks(False, None, float("nan"), target, other, truth)]
    assert [r["category"] for r in rows] == ["partial", "partial", "incorrect", "none"]
    s = S.summarise([({"cls": "metallic"}, {"improved": r}) for r in rows])["improved"]["metallic"]
    assert s["detected_pct"] == 0 and s["within10_pct"] == 0
    assert s["on_target_pct"] == 50 and s["axis10_pct"] == 25 and s["axis20_pct"] == 50
    text = S.paper_terms_table({"improved": {"metallic": s, "total": s}}, ["metallic"])
    assert "| metallic | 4 | 50.0 | 25.0 | 50.0 |" in text


def test_cache_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    rgb = rng.integers(0, 256, (48, 64, 3), dtype=np.uint8)
    target, other = np.zeros((48, 64), bool), np.zeros((48, 64), bool)
    target[10:20, 5:40] = True
    other[30:40, 10:20] = True
    meta = {"id": "tuning-metallic-0-0001", "cls": "metallic", "truth": truth_meta(target),
            "objects": [{"name": "knife"}], "target": 0}
    append_index(tmp_path, [save_case(tmp_path, Case(rgb, target, other, meta))])
    (case,) = list(load_cache(tmp_path))
    assert np.array_equal(case.rgb, rgb) and np.array_equal(case.target, target)
    assert np.array_equal(case.other, other) and case.cls == "metallic"
    assert case.meta["truth"]["angle"] == pytest.approx(meta["truth"]["angle"])
    assert list(load_cache(tmp_path, classes={"touching"})) == []


def test_pools_share_no_source():
    assert not all_texture_sources("holdout") & all_texture_sources("tuning")
    assert not all_mesh_sources("holdout") & all_mesh_sources("tuning")
    tuning_files = {s.split(":", 1)[1] for s in all_texture_sources("tuning")}
    assert not tuning_files & {s.split(":", 1)[1] for s in all_texture_sources("holdout")}
    assert any(s.startswith("procedural:") for s in all_texture_sources("tuning"))
    for cls in CLASSES:
        for pool, prefixes in (("tuning", ("objects:",)), ("holdout", ("pybullet_data:", "design:"))):
            sc = make_scene(cls, pool, 3, 1)
            assert sc["table"]["source"] in all_texture_sources(pool)
            assert all(o["source"].startswith(prefixes) for o in sc["objects"]), (cls, pool)


def test_scenes_are_deterministic_in_the_seed():
    a, b = make_scene("touching", "holdout", 5, 2), make_scene("touching", "holdout", 5, 2)
    assert a == b
    assert make_scene("touching", "holdout", 6, 2) != a
    assert make_scene("touching", "tuning", 5, 2) != a
    with pytest.raises(ValueError):
        make_scene("nope", "holdout", 0, 0)


@pytest.mark.parametrize("pool", ["tuning", "holdout"])
def test_a_board_larger_than_the_view_is_seen_from_above_its_top(pool):
    """The board's size is set in views at the table: the camera stands its sampled height
    (18-28 cm) above the board's top, and the board stays thin (its top under 13 cm)."""
    from fastorient.eval.holdout.geometry import world_points
    for cls in ("larger_than_view", "covers_view"):
        for i in range(20):
            sc = make_scene(cls, pool, 0, i)
            top = float(world_points(sc["objects"][0])[:, 2].max())
            assert top < 0.13, (cls, i, sc["objects"][0]["name"], top)
            assert sc["camera"]["position"][2] - top >= 0.18 * 0.86, (cls, i)  # tilt <= 30 deg


def test_a_stretched_board_keeps_at_most_twice_its_thickness():
    from fastorient.eval.holdout import designs as D
    from fastorient.sim.objects import OBJECTS

    def thickness(obj):
        return max(p["pos"][2] + p["size"][2] / 2 for p in obj["parts"] if p["shape"] == "box")
    own = thickness(D.project_object(np.random.default_rng(0), "sponge", "natural", 0.1, None, (1, 1)))
    board = D.project_object(np.random.default_rng(0), "sponge", "natural", 0.6, 0.3, None)
    assert "sponge" in OBJECTS and own > 0
    assert thickness(board) <= D.BOARD_THICKNESS_SCALE * own * 1.05


def test_tiny_render_truth():
    pytest.importorskip("pybullet")
    from fastorient.eval.holdout.render import Renderer
    with Renderer() as r:
        case = r.render(make_scene("metallic", "holdout", 0, 0))
        again = r.render(make_scene("metallic", "holdout", 0, 0))
    assert case.rgb.shape == (480, 640, 3) and case.target.shape == (480, 640)
    assert np.array_equal(case.rgb, again.rgb)
    t = case.meta["truth"]
    assert t["area"] > 1000 and t["centre_offset"] < 0.2
    assert not (case.target & case.other).any()
    assert case.rgb.std() > 5  # a textured table, not one colour


def _holdout_script():
    import importlib.util
    path = os.path.join(os.path.dirname(__file__), "..", "..", "bench", "holdout.py")
    spec = importlib.util.spec_from_file_location("holdout_script", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_report_names_the_network_that_ran_and_a_command_that_runs_it_again(tmp_path,
                                                                               monkeypatch):
    from fastorient.vision import target_net
    monkeypatch.setenv(target_net.NET_ENV, "")  # empty: the shipped file; restored after the test
    script = _holdout_script()
    with pytest.raises(SystemExit):
        script.main(["--target-net", str(tmp_path / "none.onnx"), "--out", str(tmp_path)])
    assert os.environ[target_net.NET_ENV] == ""
    variant = tmp_path / "variant.onnx"
    variant.write_bytes(open(target_net.MODEL_PATH, "rb").read())
    target_net.default_net.cache_clear()
    try:
        assert script.main(["--classes", "gray_on_gray", "--n-per-class", "1", "--mode", "improved",
                            "--workers", "1", "--out", str(tmp_path / "out"),
                            "--target-net", str(variant)]) == 0
    finally:
        target_net.default_net.cache_clear()
    md = (tmp_path / "out" / "holdout.md").read_text()
    assert f"--classes gray_on_gray --target-net {variant}`" in md
    assert f"network: `{variant} (sha256 " in md
