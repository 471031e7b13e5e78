"""The learned cue's rules in ``target.second_opinion``, on fake decision maps: when its
target replaces the colour cues' (a part with table beside it, clutter at the border, a mark
beside a larger object). The maps are patched in, so these check the rules, not the model."""
import numpy as np
import pytest

from fastorient import Params
from fastorient.vision import target

#: the per-pixel cue's rules (the network's are in test_vision_target_net)
PIXEL_RULES = Params(learned_target=False)


def _trimmed_case(monkeypatch, added_decision):
    """A box O at the centre of a plain table; the colour target T is its left end A and a strip
    B of table beside it (B a quarter of T); the learned cue's decision is +1 over A, the given
    value over the rest of O and -1 elsewhere (a fake map: this checks the rule, not the model)."""
    rng = np.random.default_rng(0)
    work = np.clip(rng.normal(120, 2.0, (160, 213, 3)), 0, 255).astype(np.uint8)
    work[60:100, 70:170] = (170, 170, 175)                          # O, 40x100
    colour = np.zeros((160, 213), np.uint8)
    colour[60:100, 70:115] = 255                                    # A, 40x45
    colour[60:100, 55:70] = 255                                     # B, 40x15 of table
    values = np.full((160, 213), -1.0, np.float32)
    values[60:100, 115:170] = added_decision
    values[60:100, 70:115] = 1.0
    monkeypatch.setattr(target, "object_values", lambda *a, **k: values)
    colour_target = max(target.steps.contour_regions(colour), key=lambda r: r.area)
    return work, colour_target


@pytest.mark.parametrize("added, taken", [(1.0, True), (0.75, True), (0.6, False)])
def test_a_colour_target_that_took_in_table_is_replaced_only_when_the_cue_is_surer(
        monkeypatch, added, taken):
    # the learned region holds 75% of the colour target (under PART_SHARE): it replaces it when
    # the cue's mean decision over what it adds is at least SURE_PART_OVERRULED, and never on a
    # step in the image alone (the rule for a part held whole, which tiles' edges would pass)
    assert target.SURE_PART_SHARE < 0.75 < target.PART_SHARE
    assert target.SURE_ADDED < 0.6 < target.SURE_PART_OVERRULED < 0.75
    monkeypatch.setattr(target, "sharp_new_outline", lambda *a: True)
    work, colour_target = _trimmed_case(monkeypatch, added)
    out = target.second_opinion(PIXEL_RULES, work, work, 1.0, None, colour_target)
    x, y, w, h = out.bbox
    assert (x, x + w) == ((70, 170) if taken else (55, 115))
    assert out is not colour_target if taken else out is colour_target


def _clutter_case(monkeypatch, colour_x, near_decision):
    """A plain table with two boxes of 30x40: the colour target C at x = ``colour_x`` (0: cut
    by the image border), and another object N below and right of the centre (nearer it, but
    neither covering it nor near it). The learned cue's decision is +1 over C, the given value
    over N and -1 elsewhere (a fake map: this checks the rule, not the model)."""
    rng = np.random.default_rng(0)
    work = np.clip(rng.normal(120, 2.0, (160, 213, 3)), 0, 255).astype(np.uint8)
    work[20:60, colour_x:colour_x + 30] = (200, 60, 60)              # C
    work[90:130, 125:155] = (170, 170, 175)                          # N
    values = np.full((160, 213), -1.0, np.float32)
    values[20:60, colour_x:colour_x + 30] = 1.0
    values[90:130, 125:155] = near_decision
    monkeypatch.setattr(target, "object_values", lambda *a, **k: values)
    colour = np.zeros((160, 213), np.uint8)
    colour[20:60, colour_x:colour_x + 30] = 255
    colour_target = max(target.steps.contour_regions(colour), key=lambda r: r.area)
    return work, colour_target


@pytest.mark.parametrize("colour_x, decision, taken", [
    (0, 0.7, True),      # C is cut by the border: N, nearer the centre, at SURE_OVER_CUT
    (0, 0.5, False),     # ... but not under it
    (10, 0.7, False),    # C is whole in view: N would have to be at the centre and surer
    (10, 1.0, False),
])
def test_an_object_nearer_the_centre_than_clutter_at_the_border_is_taken(
        monkeypatch, colour_x, decision, taken):
    assert target.SURE_OVER_CUT < 0.7 < target.SURE_OVERRULED
    work, colour_target = _clutter_case(monkeypatch, colour_x, decision)
    size = (work.shape[1], work.shape[0])
    assert target.cut_by_border(colour_target, size) == (colour_x == 0)
    out = target.second_opinion(PIXEL_RULES, work, work, 1.0, None, colour_target)
    assert not target.at_centre(out, size)
    x, y, w, h = out.bbox
    assert (x, y) == ((125, 90) if taken else (colour_x, 20))


def _beside_case(monkeypatch, colour_rows, box_rows, box_decision=0.6):
    """A plain table with a red mark C (40 wide, rows ``colour_rows``) and a larger gray box N
    (40 wide, rows ``box_rows``), 8 px apart or more. The learned cue's decision is +1 over C
    (it is "object" to the cue too), ``box_decision`` over N and -1 elsewhere (a fake map: this
    checks the rule, not the model). Returns the image, C's region and the image size."""
    rng = np.random.default_rng(0)
    work = np.clip(rng.normal(120, 2.0, (160, 213, 3)), 0, 255).astype(np.uint8)
    values = np.full((160, 213), -1.0, np.float32)
    colour = np.zeros((160, 213), np.uint8)
    for (y0, y1), rgb, decision in ((box_rows, (170, 170, 175), box_decision),
                                    (colour_rows, (200, 60, 60), 1.0)):
        work[y0:y1, 86:126] = rgb
        values[y0:y1, 86:126] = decision
    colour[colour_rows[0]:colour_rows[1], 86:126] = 255
    monkeypatch.setattr(target, "object_values", lambda *a, **k: values)
    colour_target = max(target.steps.contour_regions(colour), key=lambda r: r.area)
    return work, colour_target, (work.shape[1], work.shape[0])


@pytest.mark.parametrize("decision, taken", [(0.6, True), (0.3, False)])
def test_a_larger_object_that_the_cue_found_nearer_the_centre_replaces_a_mark_beside_it(
        monkeypatch, decision, taken):
    # N covers the centre; the mark above it is near the centre (so the nearer-object rule
    # does not apply) but does not cover it. N replaces it when the cue is sure of N to
    # SURE_ADDED (0.3: the faint disc that the cue sees over the centre of a plain table)
    assert 0.3 < target.SURE_ADDED <= 0.6 < target.SURE_OVERRULED
    work, mark, size = _beside_case(monkeypatch, (58, 68), (76, 106), decision)
    assert target.near_centre(mark, size) and not target.steps.covers_centre(mark, size)
    out = target.second_opinion(PIXEL_RULES, work, work, 1.0, None, mark)
    if taken:
        assert target.steps.covers_centre(out, size) and out.bbox[1] >= 74
    else:
        assert out is mark


def test_a_colour_target_over_the_centre_is_kept_beside_a_larger_object_of_the_cue(monkeypatch):
    work, over, size = _beside_case(monkeypatch, (72, 86), (96, 126))
    assert target.steps.covers_centre(over, size)
    assert target.second_opinion(PIXEL_RULES, work, work, 1.0, None, over) is over
