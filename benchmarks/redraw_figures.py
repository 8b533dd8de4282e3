"""Redraw the collapse figures of docs/results/ with the current figure (not part of CI).

    python benchmarks/redraw_figures.py case1_2d_s1 case2_2d_s1     # rerun, redraw
    python benchmarks/redraw_figures.py --annotate case1_3d_s1      # no rerun (see below)

A rerun takes its options from the committed JSON record (case, dim, scale, seed, grains,
law, friction, rolling resistance, restitution; the packing from PACKING) and draws
:func:`granular.viz.collapse_figure`. The new figure replaces the committed one only when
the rerun's deposit (particles; height, length, inclination and the baffle-2 figures to
the decimals the docs quote) equals the record's; otherwise the differences are printed
and the committed figure is kept. The JSON record is never rewritten.

``--annotate`` is for runs too long to repeat (3D at full size: 15 min to 2 h each). The
records hold no profile, so the committed figure is kept as it is and the paper's
deposits (:func:`granular.viz.figures.paper_outlines`) are drawn onto its deposit axes,
whose frame is found in the image and whose limits the old figure set from the record
(x to 1 m, or 1.1 x the front past 0.8 m; z to 1.15 x max(H, height)); the comparison
table goes in a strip below. A figure whose frame is not found, or whose frame does not
have the aspect those limits give, is left alone.
"""
import argparse
import json
import math
import os
import re
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "docs", "results")
sys.path.insert(0, os.path.join(HERE, ".."))

from granular.scenes.collapse import CASES  # noqa: E402

#: Records made from poured 3D columns (docs/results.md): rerun with the same packing.
PACKING = {"case1_3d_s2_seed1": "pour"}
#: What must agree, and to how many decimals (the docs quote these roundings).
QUOTED = (("particles", 0), ("height_mm", 0), ("length_mm", 0), ("angle_deg", 1),
          ("baffle2_height_mm", 0), ("baffle2_angle_deg", 1))


def job_options(record, stem):
    """The keyword arguments of ``run_collapse_job`` that made ``record``."""
    model = record["model"]

    def number(name):
        m = re.search(name + r"=([-+.e0-9]+)", model)
        return None if m is None else float(m.group(1))

    law = "hertz" if model.startswith("HertzModel") else "linear"
    if law == "hertz":
        restitution = number("restitution")
    else:
        zeta = number("dp_nratio")
        restitution = round(math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta * zeta)), 3)
    grains = record.get("grains") or "balls"
    return dict(case=record["case"], dim=record["dim"], scale=record["scale"],
                seed=record.get("seed", 0), grains=None if grains == "balls" else grains,
                law=law, fric=number("fric"), rr_fric=number("rr_fric"),
                restitution=restitution, local_damping=record.get("local_damping", 0.0),
                packing=PACKING.get(stem))


def differences(old, new):
    """``[(key, old, new)]`` where the rerun's quoted figures differ from the record's."""
    out = []
    for key, decimals in QUOTED:
        if key in old or key in new:
            a, b = old.get(key), new.get(key)
            if a is None or b is None or round(a, decimals) != round(b, decimals):
                out.append((key, a, b))
    return out


def rerun(stem, log):
    from granular.tools.collapse import json_record, run_collapse_job
    from granular.viz import collapse_figure
    with open(os.path.join(OUT, stem + ".json")) as f:
        old = json.load(f)
    opts = job_options(old, stem)
    sim, result = run_collapse_job(**opts)
    new = json_record(result)
    diff = differences(old, new)
    line = (f"{stem}: steps {old['steps']} -> {new['steps']}, height {old['height_mm']:.3f} -> "
            f"{new['height_mm']:.3f}, length {old['length_mm']:.3f} -> {new['length_mm']:.3f}, "
            f"angle {old['angle_deg']:.4f} -> {new['angle_deg']:.4f}, wall {new['wall_s']:.0f} s")
    if diff:
        line += "; DIFFERS, figure kept: " + ", ".join(f"{k} {a} -> {b}" for k, a, b in diff)
        with tempfile.NamedTemporaryFile(suffix=".json", delete=False, mode="w",
                                         prefix=stem + "_") as f:
            json.dump(new, f, indent=2)
        line += f" (rerun's record: {f.name})"
    else:
        collapse_figure(sim, result, os.path.join(OUT, stem + ".png"))
        line += "; figure redrawn"
    print(line, flush=True)
    log.write(line + "\n")
    log.flush()


def axes_frame(image, x_max_frac=0.62):
    """``(left, top, right, bottom)`` pixels of the deposit axes' frame: the first and
    last rows of the image's left part holding a dark run longer than a third of it."""
    dark = np.all(image[:, :, :3] < 0.25, axis=2)
    width = int(dark.shape[1] * x_max_frac)
    rows = []
    for i, row in enumerate(dark[:, :width]):
        edges = np.flatnonzero(np.diff(np.concatenate([[0], row.astype(np.int8), [0]])))
        runs = edges.reshape(-1, 2)
        if len(runs):
            k = np.argmax(runs[:, 1] - runs[:, 0])
            if runs[k, 1] - runs[k, 0] > width / 3:
                rows.append((i, runs[k, 0], runs[k, 1] - 1))
    if len(rows) < 2:
        return None
    (top, left, right), (bottom, _, _) = rows[0], rows[-1]
    return left, top, right, bottom


def old_limits(record):
    """The axis limits the figure of issue 16 and before set from the record [m] (the same
    rule as :func:`granular.viz.figures.profile_limits`)."""
    from granular.viz.figures import profile_limits
    x_max, z_max = profile_limits(dict(length_m=record["length_mm"] / 1e3, H=record["H"],
                                       height_m=record["height_mm"] / 1e3))
    return (0.0, x_max), (0.0, z_max)


def annotate(stem, log):
    """The committed figure of ``stem`` with the paper's deposits and the comparison table."""
    from matplotlib import image as mpimg
    from matplotlib.figure import Figure
    from granular.scenes.collapse import case_geometry
    from granular.viz.figures import comparison_table, draw_paper_outlines
    path = os.path.join(OUT, stem + ".png")
    with open(os.path.join(OUT, stem + ".json")) as f:
        record = json.load(f)
    if (record["L"], record["H"]) == case_geometry(record["case"])[:2]:
        record["paper_particles"] = CASES[record["case"]][0]
    image = mpimg.imread(path)
    frame = axes_frame(image)
    (x0, x1), (z0, z1) = old_limits(record)
    if frame is None:
        return _skip(stem, "no axes frame found", log)
    left, top, right, bottom = frame
    aspect = ((right - left) / (bottom - top)) / ((x1 - x0) / (z1 - z0))
    if abs(aspect - 1.0) > 0.03:
        return _skip(stem, f"frame {frame} does not have the limits' aspect ({aspect:.3f})",
                     log)
    h_px, w_px = image.shape[:2]
    strip = int(0.3 * h_px)
    dpi = 130
    fig = Figure(figsize=(w_px / dpi, (h_px + strip) / dpi), dpi=dpi)
    total = h_px + strip
    ax_img = fig.add_axes([0, strip / total, 1, h_px / total])
    ax_img.imshow(image, aspect="auto", interpolation="none")
    ax_img.axis("off")
    over = fig.add_axes([left / w_px, (strip + h_px - bottom) / total,
                         (right - left) / w_px, (bottom - top) / total])
    over.set_xlim(x0, x1)
    over.set_ylim(z0, z1)
    over.axis("off")
    draw_paper_outlines(over, record)
    ax_t = fig.add_axes([0.04, 0.02, 0.5, strip / total - 0.03])
    comparison_table(ax_t, record)
    handles, labels = over.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower left", bbox_to_anchor=(0.56, 0.04), fontsize=8,
               title="the paper's deposits (outlines drawn on the figure)", title_fontsize=8)
    fig.savefig(path, dpi=dpi)
    _skip(stem, f"annotated (frame {frame})", log)


def _skip(stem, why, log):
    line = f"{stem}: {why}"
    print(line, flush=True)
    log.write(line + "\n")
    log.flush()


def main():
    p = argparse.ArgumentParser()
    p.add_argument("stems", nargs="+", help="e.g. case1_2d_s1 (docs/results/STEM.json)")
    p.add_argument("--annotate", action="store_true",
                   help="add the paper's values to the committed figure, no rerun")
    p.add_argument("--log", default=os.path.join(tempfile.gettempdir(), "redraw_figures.log"))
    args = p.parse_args()
    with open(args.log, "a") as log:
        for stem in args.stems:
            (annotate if args.annotate else rerun)(stem, log)


if __name__ == "__main__":
    main()
