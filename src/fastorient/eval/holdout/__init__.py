"""Held-out sets of hard cases for FastOrient, rendered in 3D with PyBullet (issue 14, item 3).

- :mod:`.sources` -- table textures (real photographs of installed packages for the holdout
  pool; the project's procedural textures for the tuning pool) and object sources;
- :mod:`.designs` -- materials, the holdout pool's meshes and primitive tools, the tuning pool's
  recoloured project objects; :mod:`.geometry` -- objects as data, rest heights, footprints;
- :mod:`.scenes` -- the classes, seeded scene generators (``make_scene``);
- :mod:`.render` -- one BulletClient per process, the truth masks (``Renderer``, ``Case``);
- :mod:`.cache` -- cases on disk (``load_cache``); :mod:`.runner` -- workers;
- :mod:`.score` -- the scoring rules and the report; :mod:`.gallery` -- the worst overlays.

The detector engineer tunes on the ``tuning`` pool only, never on ``holdout``.
"""
from fastorient.eval.holdout.cache import load_cache  # noqa: F401
from fastorient.eval.holdout.scenes import CLASSES, make_scene  # noqa: F401
