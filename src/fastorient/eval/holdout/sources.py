"""Where the held-out and the tuning scenes take their table textures and their objects from.

Two pools that share no source (``test_eval_holdout`` checks it):

- ``holdout``: tables textured from real photographs that installed packages ship
  (scikit-image's data images, pybullet_data's table, tray and stadium grass), and real-world
  meshes of pybullet_data (duck, teddy, bunny scan, mug, lego, jenga, domino, toys, soccer ball,
  torus), plus tools built here from primitives (rods, knives, scissors, forceps, ...; see
  :mod:`fastorient.eval.holdout.designs`);
- ``tuning``: the project's own procedural table textures
  (:func:`fastorient.sim.backgrounds.surface_texture`, and the paving, gravel and printed page of
  :mod:`fastorient.eval.holdout.textures`), photographs of the same packages that the
  held-out pool does not use, and the project's own objects
  (:data:`fastorient.sim.objects.OBJECTS`), recoloured.

A texture is named by a source id (``"skimage:brick.png"``, ``"procedural:desk"``), a crop
(x0, y0, x1, y1 in the source's pixels, or None) and a look (``natural``, ``gray``, ``bright``,
``dark``, ``bright_gray``, ``dark_gray``); :func:`texture_image` makes the RGB array and
:func:`texture_file` a cached PNG of it for ``p.loadTexture``.
"""
from __future__ import annotations

import hashlib
import os
import tempfile
from functools import lru_cache
from pathlib import Path

import cv2
import numpy as np

POOLS = ("holdout", "tuning")
LOOKS = ("natural", "gray", "bright", "dark", "bright_gray", "dark_gray")


def _skimage_dir() -> Path:
    import skimage
    return Path(skimage.__file__).parent / "data"


def _pybullet_data_dir() -> Path:
    import pybullet_data
    return Path(pybullet_data.getDataPath())


# (source id, crop, physical size of one tile in m) per table family of the holdout pool.
# Crops keep the part of each photograph that looks like a surface a thing could lie on.
HOLDOUT_TABLES = {
    "gray": [("skimage:brick.png", None, 0.80), ("skimage:gravel.png", None, 0.50),
             ("skimage:moon.png", (60, 60, 300, 300), 0.60),
             ("skimage:camera.png", (380, 300, 512, 512), 0.50),
             ("pybullet_data:tray/tray.jpg", (250, 450, 600, 1100), 0.60),
             ("skimage:grass.png", None, 0.50),
             ("pybullet_data:table/table.png", None, 0.90),
             ("skimage:coffee.png", (0, 0, 100, 220), 0.60),
             ("skimage:motorcycle_left.png", (60, 430, 330, 500), 0.60)],
    "bright": [("pybullet_data:table/table.png", None, 0.90), ("skimage:text.png", None, 0.45),
               ("skimage:page.png", (0, 100, 384, 191), 0.45),
               ("skimage:camera.png", (240, 0, 390, 110), 0.50),
               ("skimage:moon.png", (60, 60, 300, 300), 0.60),
               ("pybullet_data:tray/tray.jpg", (250, 450, 600, 1100), 0.60)],
    "dark": [("skimage:rocket.jpg", (190, 0, 430, 120), 0.60),
             ("skimage:camera.png", (20, 330, 110, 500), 0.50),
             ("skimage:gravel.png", None, 0.50), ("skimage:brick.png", None, 0.80),
             ("skimage:grass.png", None, 0.50),
             ("pybullet_data:roboschool/models_outdoor/stadium/stadium_grass.jpg", None, 0.80)],
    "textured": [("skimage:brick.png", None, 0.80), ("skimage:gravel.png", None, 0.50),
                 ("skimage:grass.png", None, 0.50),
                 ("skimage:coffee.png", (0, 0, 100, 220), 0.60),
                 ("skimage:coffee.png", (500, 120, 600, 400), 0.60),
                 ("skimage:chelsea.png", (120, 0, 330, 70), 0.50),
                 ("skimage:motorcycle_left.png", (60, 430, 330, 500), 0.60),
                 ("skimage:rocket.jpg", (190, 0, 430, 120), 0.60),
                 ("pybullet_data:table/table.png", None, 0.90),
                 ("pybullet_data:tray/tray.jpg", (250, 450, 600, 1100), 0.60),
                 ("pybullet_data:roboschool/models_outdoor/stadium/stadium_grass.jpg", None, 0.80),
                 ("skimage:text.png", None, 0.45)],
}

# The tuning pool: the project's five procedural surfaces, and photographs that the held-out
# pool never uses (a terrain render and a height map of pybullet_data, and scikit-image's
# microscopy, fundus and deep-field images), in the same families.
_TERRAIN = ("pybullet_data:heightmaps/gimp_overlay_out.png", None, 0.6)
_CLOUDS = ("pybullet_data:heightmaps/wm_height_out.png", None, 0.8)
_VESSELS = ("skimage:microaneurysms.png", None, 0.4)
_TISSUE = ("skimage:ihc.png", None, 0.5)
_STARS = ("skimage:hubble_deep_field.jpg", None, 0.6)
_PAGE = ("generated:page", None, 0.45)
_PAVING = ("generated:paving", None, 0.8)
_GRAVEL = ("generated:gravel", None, 0.5)
TUNING_TABLES = {
    "gray": [("procedural:desk", None, 0.5), ("procedural:open_lab", None, 0.5),
             ("procedural:beige", None, 0.5), ("procedural:dark", None, 0.4),
             _TERRAIN, _CLOUDS, _VESSELS, _PAVING, _GRAVEL],
    "bright": [("procedural:white", None, 0.5), ("procedural:beige", None, 0.5),
               ("procedural:desk", None, 0.5), _CLOUDS, _TISSUE, _VESSELS, _PAGE],
    "dark": [("procedural:dark", None, 0.4), ("procedural:desk", None, 0.5),
             ("procedural:open_lab", None, 0.5), _TERRAIN, _STARS, _TISSUE, _GRAVEL],
    "textured": [("procedural:beige", None, 0.5), ("procedural:open_lab", None, 0.5),
                 ("procedural:desk", None, 0.5), ("procedural:white", None, 0.5),
                 ("procedural:dark", None, 0.4), _TERRAIN, _TISSUE, _STARS,
                 ("skimage:retina.jpg", (300, 300, 700, 600), 0.6),
                 ("skimage:astronaut.png", (0, 0, 120, 200), 0.5), _PAVING, _PAGE],
}

#: The look each table family is shown with (drawn from these).
FAMILY_LOOKS = {"gray": ("gray", "gray", "dark_gray", "bright_gray"),
                "bright": ("bright", "bright_gray"), "dark": ("dark", "dark_gray"),
                "textured": ("natural",)}

# Real-world meshes of pybullet_data: file, texture (None: coloured by the scene), the rotation
# (roll, pitch, yaw) that stands or lays the mesh the way it rests, and a size range (m, longest
# side). Teddy, bunny and the lego brick are scans/models without texture coordinates.
HOLDOUT_MESHES = {
    "duck": ("duck.obj", "duckCM.png", (1.5708, 0.0, 0.0), (0.08, 0.16)),
    "teddy": ("teddy2_VHACD_CHs.obj", None, (0.0, 0.0, 0.0), (0.10, 0.16)),
    "bunny": ("bunny.obj", None, (0.0, 0.0, 0.0), (0.08, 0.16)),
    "mug": ("objects/mug.obj", None, (0.0, 0.0, 0.0), (0.09, 0.13)),
    "mug_lying": ("objects/mug.obj", None, (1.5708, 0.0, 0.0), (0.10, 0.14)),
    "lego": ("lego/lego.obj", None, (3.1416, 0.0, 0.0), (0.06, 0.12)),
    "jenga": ("jenga/jenga.obj", "jenga/jenga.png", (0.0, 0.0, 0.0), (0.10, 0.20)),
    "domino": ("domino/domino.obj", "domino/domino.jpg", (1.5708, 0.0, 0.0), (0.06, 0.14)),
    "toy_cylinder": ("toys/cylinder.obj", None, (0.0, 0.0, 0.0), (0.06, 0.12)),
    "toy_prism": ("toys/prism.obj", None, (0.0, 0.0, 0.0), (0.06, 0.12)),
    "soccerball": ("soccerball.obj", None, (0.0, 0.0, 0.0), (0.07, 0.12)),
    "torus": ("torus/torus_textured.obj", None, (1.5708, 0.0, 0.0), (0.08, 0.15)),
}
#: Meshes whose material file gives them a texture of their own (shown in any material).
TEXTURED_MESHES = ("duck", "jenga", "domino", "soccerball", "torus")
#: Each mesh's scale per axis before sizing (jenga's URDF stretches a unit cube into a block).
MESH_AXIS_SCALE = {"jenga": (0.15, 0.05, 0.03)}


def table_sources(pool: str) -> dict:
    """The table families of ``pool`` (``holdout`` or ``tuning``)."""
    if pool not in POOLS:
        raise ValueError(f"pool must be one of {POOLS}, got {pool!r}")
    return HOLDOUT_TABLES if pool == "holdout" else TUNING_TABLES


def all_texture_sources(pool: str) -> set:
    """Every texture source id ``pool`` draws from."""
    return {src for fam in table_sources(pool).values() for src, _, _ in fam}


def all_mesh_sources(pool: str) -> set:
    """Every object source id ``pool`` draws from (meshes, designs or the project's objects)."""
    if pool == "holdout":
        from fastorient.eval.holdout.designs import DESIGNS
        return ({"pybullet_data:" + m[0] for m in HOLDOUT_MESHES.values()}
                | {"pybullet_data:" + m[1] for m in HOLDOUT_MESHES.values() if m[1]}
                | {"design:" + name for name in DESIGNS})
    from fastorient.sim.objects import OBJECTS
    return {"objects:" + name for name in OBJECTS}


def source_path(source: str) -> Path:
    """The file of a ``skimage:`` or ``pybullet_data:`` source id."""
    kind, name = source.split(":", 1)
    if kind == "skimage":
        return _skimage_dir() / name
    if kind == "pybullet_data":
        return _pybullet_data_dir() / name
    raise ValueError(f"not a file source: {source}")


@lru_cache(maxsize=32)
def _source_rgb(source: str) -> np.ndarray:
    kind, name = source.split(":", 1)
    if kind == "procedural":
        from fastorient.sim.backgrounds import surface_texture
        return surface_texture(name)
    if kind == "generated":
        from fastorient.eval.holdout.textures import generated_texture
        return generated_texture(name)
    img = cv2.imread(str(source_path(source)), cv2.IMREAD_COLOR)
    if img is None:
        raise FileNotFoundError(source)
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def texture_image(source: str, crop, look: str, max_px: int = 768) -> np.ndarray:
    """The RGB uint8 table texture: ``source`` cropped, then given ``look``."""
    if look not in LOOKS:
        raise ValueError(f"look must be one of {LOOKS}, got {look!r}")
    img = _source_rgb(source)
    if crop is not None:
        x0, y0, x1, y1 = crop
        img = img[y0:y1, x0:x1]
    scale = max_px / max(img.shape[:2])
    if scale < 1:
        img = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    f = img.astype(np.float32)
    if "gray" in look:
        g = f @ np.array([0.299, 0.587, 0.114], np.float32)
        f = np.repeat(g[..., None], 3, axis=2)
    mean = float(f.mean())
    if look.startswith("bright"):
        # Lift towards white keeping the texture (a light board, a sheet of paper).
        f = 215.0 + (f - mean) * 0.55
    elif look.startswith("dark"):
        f = 38.0 + (f - mean) * 0.35
    elif look == "gray":
        f = 128.0 + (f - mean) * 0.8
    return np.clip(f, 0, 255).astype(np.uint8)


def _cache_root() -> Path:
    root = Path(tempfile.gettempdir()) / f"fastorient-holdout-{os.getuid()}"
    root.mkdir(parents=True, exist_ok=True)
    return root


def texture_file(source: str, crop, look: str) -> Path:
    """A PNG of :func:`texture_image` (cached by its arguments) for ``p.loadTexture``."""
    key = hashlib.sha1(f"{source}|{crop}|{look}|v1".encode()).hexdigest()[:16]
    path = _cache_root() / f"tex_{key}.png"
    if not path.exists():
        tmp = path.with_name(f".{path.stem}.{os.getpid()}.png")
        cv2.imwrite(str(tmp), cv2.cvtColor(texture_image(source, crop, look), cv2.COLOR_RGB2BGR))
        os.replace(tmp, path)
    return path


def texture_aspect(source: str, crop) -> float:
    """Width / height of a texture's image (its tiles keep it: nothing is stretched)."""
    if crop is not None:
        return (crop[2] - crop[0]) / (crop[3] - crop[1])
    h, w = _source_rgb(source).shape[:2]
    return w / h


def grid_mesh_file(tile_x: float, tile_y: float, size: float = 2.4) -> Path:
    """A square OBJ about ``size`` m wide, z up, centred, of tiles ``tile_x`` x ``tile_y`` m,
    with mirrored texture coordinates on every other tile (a photograph repeats without
    seams)."""
    path = _cache_root() / f"grid_{tile_x:.4f}_{tile_y:.4f}_{size:.2f}.obj"
    if path.exists():
        return path
    nx, ny = max(2, int(np.ceil(size / tile_x))), max(2, int(np.ceil(size / tile_y)))
    hx, hy = nx * tile_x / 2, ny * tile_y / 2
    lines, faces = [], []
    for i in range(nx):
        for j in range(ny):
            x0, y0 = -hx + i * tile_x, -hy + j * tile_y
            x1, y1 = x0 + tile_x, y0 + tile_y
            u0, u1 = (0, 1) if i % 2 == 0 else (1, 0)
            v0, v1 = (0, 1) if j % 2 == 0 else (1, 0)
            k = 4 * (i * ny + j)
            lines += [f"v {x0:.4f} {y0:.4f} 0", f"v {x1:.4f} {y0:.4f} 0",
                      f"v {x1:.4f} {y1:.4f} 0", f"v {x0:.4f} {y1:.4f} 0"]
            lines += [f"vt {u0} {v0}", f"vt {u1} {v0}", f"vt {u1} {v1}", f"vt {u0} {v1}"]
            faces += [f"f {k + 1}/{k + 1}/1 {k + 2}/{k + 2}/1 {k + 3}/{k + 3}/1",
                      f"f {k + 1}/{k + 1}/1 {k + 3}/{k + 3}/1 {k + 4}/{k + 4}/1"]
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.obj")
    tmp.write_text("\n".join(lines + ["vn 0 0 1"] + faces) + "\n")
    os.replace(tmp, path)
    return path


@lru_cache(maxsize=32)
def mesh_vertices(file: str) -> np.ndarray:
    """The vertices (Nx3) of a pybullet_data OBJ, as written in the file."""
    path = _pybullet_data_dir() / file
    with open(path) as fh:
        return np.array([[float(v) for v in line.split()[1:4]] for line in fh
                         if line.startswith("v ")])
