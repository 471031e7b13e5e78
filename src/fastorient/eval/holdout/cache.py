"""The case cache: rendered cases on disk, so detection can run again without rendering.

Layout of a cache folder ``DIR``::

    DIR/cases.jsonl            one JSON object per line: a case's metadata (see below)
    DIR/<cls>/<id>_rgb.png     the 640x480 RGB image (8-bit, 3 channels)
    DIR/<cls>/<id>_target.png  the target's visible pixels (8-bit, 255 = target)
    DIR/<cls>/<id>_other.png   every other object's visible pixels (8-bit, 255 = other)

Each metadata line has ``id``, ``cls``, ``pool``, ``seed``, ``index``, ``table`` (texture source,
crop, look, tile size), ``camera`` (position, rotation columns x right / y down / z forward,
height, tilt, roll), ``light``, ``objects`` (name, source, material of each; ``target`` indexes
it), ``truth`` (``area``, ``angle`` in radians -- MATLAB regionprops convention, image +x
counter-clockwise on screen --, ``elongation``, ``elongated``, ``centre_offset`` as a fraction of
the width, ``touches_border``, ``fraction_of_view``) and ``files`` (the three PNGs, relative).

    from fastorient.eval.holdout import load_cache
    for case in load_cache("/tmp/hard_tune"):           # Case objects, in file order
        case.rgb, case.target, case.other, case.cls, case.meta
"""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Iterator, Optional

import cv2
import numpy as np

from fastorient.eval.holdout.render import Case

INDEX = "cases.jsonl"


def _files(case_id: str, cls: str) -> dict:
    return {k: f"{cls}/{case_id}_{k}.png" for k in ("rgb", "target", "other")}


def save_case(root, case: Case) -> dict:
    """Write ``case``'s PNGs under ``root``; return its metadata line (not yet indexed)."""
    root = Path(root)
    files = _files(case.case_id, case.cls)
    (root / case.cls).mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(root / files["rgb"]), cv2.cvtColor(case.rgb, cv2.COLOR_RGB2BGR))
    cv2.imwrite(str(root / files["target"]), case.target.astype(np.uint8) * 255)
    cv2.imwrite(str(root / files["other"]), case.other.astype(np.uint8) * 255)
    return dict(case.meta, files=files)


def append_index(root, metas) -> None:
    """Append metadata lines to ``root``'s index (only the parent process writes it)."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    with open(root / INDEX, "a") as fh:
        for meta in metas:
            fh.write(json.dumps(meta, sort_keys=True) + "\n")


def cached_ids(root) -> set:
    """The ids already in ``root``'s index (empty when there is none)."""
    path = Path(root) / INDEX
    if not path.exists():
        return set()
    return {json.loads(line)["id"] for line in open(path) if line.strip()}


def load_case(root, meta: dict) -> Case:
    """The :class:`Case` of one metadata line of ``root``."""
    root = Path(root)
    files = meta["files"]
    bgr = cv2.imread(str(root / files["rgb"]), cv2.IMREAD_COLOR)
    if bgr is None:
        raise FileNotFoundError(root / files["rgb"])
    target = cv2.imread(str(root / files["target"]), cv2.IMREAD_GRAYSCALE) > 127
    other = cv2.imread(str(root / files["other"]), cv2.IMREAD_GRAYSCALE) > 127
    return Case(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), target, other, meta)


def load_cache(root, classes: Optional[set] = None) -> Iterator[Case]:
    """Every case of the cache folder ``root`` (only ``classes`` when given), in index order;
    a case id listed twice is loaded once (its last line)."""
    path = Path(root) / INDEX
    metas = {}
    with open(path) as fh:
        for line in fh:
            if line.strip():
                meta = json.loads(line)
                metas[meta["id"]] = meta
    for meta in metas.values():
        if classes is None or meta["cls"] in classes:
            yield load_case(root, meta)


def write_readme(root, pool: str, n_per_class: int, seed: int) -> Path:
    """A README.txt describing the folder (the module docstring, with how it was made)."""
    path = Path(root) / "README.txt"
    text = (f"Hard cases for FastOrient, pool '{pool}' ({n_per_class} per class, seed {seed}).\n"
            f"Made by: python bench/holdout.py --pool {pool} --n-per-class {n_per_class} "
            f"--seed {seed} --cache {os.path.abspath(root)}\n"
            "Load it (from /work/main, after `source build/devel/setup.bash`):\n"
            "    from fastorient.eval.holdout import load_cache\n"
            f"    for case in load_cache('{os.path.abspath(root)}'):\n"
            "        case.rgb (HxWx3 uint8 RGB), case.target / case.other (HxW bool),\n"
            "        case.cls, case.meta (dict; case.meta['truth']['angle'] in radians)\n")
    if pool == "tuning":
        text += ("TUNING pool: the project's own procedural table textures and its own objects,\n"
                 "recoloured. Tune on these; never on the holdout pool.\n")
    from fastorient.eval.holdout.scenes import DESCRIPTIONS
    text += "\nClasses:\n" + "".join(f"  {k}: {v}\n" for k, v in DESCRIPTIONS.items())
    text += "\n" + __doc__ + "\nRules of the scoring: see fastorient/eval/holdout/score.py.\n"
    path.write_text(text)
    return path
