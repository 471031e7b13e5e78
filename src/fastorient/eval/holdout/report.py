"""Run the hard cases end to end: render or load, detect, score, and write ``holdout.md``,
``gallery.png`` (improved mode's worst) and ``gallery_paper.png`` and ``results.jsonl``."""
from __future__ import annotations

import json
import time
from pathlib import Path

from fastorient.eval.holdout import score as S
from fastorient.eval.holdout.gallery import gallery, worst
from fastorient.eval.holdout.scenes import CLASSES, DESCRIPTIONS, INFORMATIONAL
from fastorient.vision.target_net import MODEL_PATH, describe_network, network_path


def sources_text(pool: str) -> str:
    """The sources of ``pool`` as markdown bullets."""
    from fastorient.eval.holdout.designs import DESIGNS
    from fastorient.eval.holdout.sources import HOLDOUT_MESHES, table_sources
    lines = ["Table textures (family: source [crop x0,y0,x1,y1], tile size of its longer side):"]
    for fam, opts in table_sources(pool).items():
        items = ", ".join(f"`{s}`" + (f" [{','.join(map(str, c))}]" if c else "") + f" {t} m"
                          for s, c, t in opts)
        lines.append(f"- {fam}: {items}")
    if pool == "holdout":
        lines.append("- looks: natural (textured), gray (desaturated), bright / dark (lifted "
                     "or lowered, contrast kept), bright_gray / dark_gray")
        lines.append("\nObjects: pybullet_data meshes " + ", ".join(
            f"`{k}` ({v[0]}{', texture ' + v[1] if v[1] else ''})" for k, v in HOLDOUT_MESHES.items())
            + "; tools built from primitives: " + ", ".join(f"`{k}`" for k in DESIGNS) + ".")
    else:
        lines.append("\nObjects: the project's `fastorient.sim.objects.OBJECTS`, scaled and "
                     "recoloured.")
    return "\n".join(lines)


def run(pool: str, n_per_class: int, seed: int, out, modes, workers: int = 1, cache=None,
        classes=CLASSES, log=print) -> dict:
    """Everything of ``bench/holdout.py``; returns the summary."""
    from fastorient.eval.holdout.runner import render_cases
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    results = []
    for meta, rows in render_cases(classes, pool, n_per_class, seed, cache, modes, workers):
        results.append((meta, rows))
        if len(results) % 100 == 0:
            log(f"  {len(results)} cases, {time.time() - t0:.0f} s")
    elapsed = time.time() - t0
    summary = S.summarise(results, INFORMATIONAL)
    with open(out / "results.jsonl", "w") as fh:
        for meta, rows in results:
            fh.write(json.dumps({"id": meta["id"], "cls": meta["cls"], "truth": meta["truth"],
                                 "rows": rows}, sort_keys=True) + "\n")
    tab = S.table(summary, classes, INFORMATIONAL)
    galleries = _galleries(results, modes, out, pool, cache)
    cmd = (f"python bench/holdout.py --pool {pool} --n-per-class {n_per_class} --seed {seed} "
           f"--mode {'both' if len(modes) == 2 else modes[0]} --out {out}"
           + (f" --cache {cache}" if cache else "")
           + (f" --classes {','.join(classes)}" if tuple(classes) != tuple(CLASSES) else "")
           + (f" --target-net {network_path()}" if network_path() != MODEL_PATH else ""))
    md = [f"# FastOrient on the hard cases, pool `{pool}`", "",
          f"`{cmd}` -- {len(results)} cases in {elapsed:.0f} s ({workers} workers).", "",
          f"The learned target's network: `{describe_network()}`.", "",
          tab, "", "Outcomes:", "", S.categories_table(summary, classes), "",
          "In the paper's terms (found in full or in part; see the rules):", "",
          S.paper_terms_table(summary, classes, INFORMATIONAL), "",
          "## Classes", ""] + [f"- `{k}`: {v}" for k, v in DESCRIPTIONS.items() if k in classes] + [
          "", "## Scenes", "",
          "PyBullet TinyRenderer with shadows, 640x480, 75 degrees diagonal field of view (the "
          "project's `WristCamera`); the camera 18-40 cm above the table (18-28 cm for the "
          "border and larger-than-view classes), top approach (tilt under 5 degrees) or angulated "
          "(10-30 degrees), rolled at random; light direction (elevation 45-85 degrees, lower for "
          "highlights and cast shadows), colour, ambient, diffuse and specular coefficients "
          "drawn per scene; the target's centre within 12% of the image size from its centre.",
          "", "## Sources", "", sources_text(pool), "", "## Rules", "",
          S.__doc__.split("Rules (one frame, one detection):", 1)[1].strip(), "",
          "## Galleries", ""] + [f"- `{g.name}`" for g in galleries]
    (out / "holdout.md").write_text("\n".join(md) + "\n")
    log(tab)
    log(f"{len(results)} cases in {elapsed:.0f} s; wrote {out / 'holdout.md'}")
    return summary


def _galleries(results, modes, out: Path, pool: str, cache) -> list:
    from fastorient import FastOrient, Params
    from fastorient.eval.holdout.cache import load_case
    from fastorient.eval.holdout.render import Renderer
    from fastorient.eval.holdout.scenes import make_scene
    renderer = None

    def load(meta):
        nonlocal renderer
        if cache and "files" in meta:
            return load_case(cache, meta)
        if renderer is None:
            renderer = Renderer()
        return renderer.render(make_scene(meta["cls"], meta["pool"], meta["seed"], meta["index"]))

    paths = []
    for mode in modes:
        fo = FastOrient(Params(mode=mode))
        name = "gallery.png" if mode == "improved" or len(modes) == 1 else f"gallery_{mode}.png"
        picked = worst(results, mode, n=16, per_class=2, skip=INFORMATIONAL)
        paths.append(gallery(picked, load, lambda case, fo=fo: fo.detect(case.rgb), out / name,
                             f"pool {pool}, {mode} mode: the worst cases (at most 2 a class)"))
    if renderer is not None:
        renderer.close()
    return paths
