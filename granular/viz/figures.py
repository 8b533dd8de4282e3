"""The figures the ``granular`` commands save, drawn from what the tools return.

The tools (``granular.tools``) compute and measure; drawing is this layer's part, so a
tool runs without matplotlib's figure machinery and the command line (``granular.cli``)
saves a figure only when asked. Each function returns a ``matplotlib.figure.Figure``
(no pyplot: the user's backend is left alone) and saves it when given a ``path``.
"""
import math

import numpy as np

from ..scenes.collapse import grain_word
from .balls import plot_balls


def pour_figure(sim, report, path=None):
    """The poured pile coloured by displacement [mm] (``granular demo --plot``); returns
    the figure.

    ``sim, report`` are what :func:`granular.tools.demo.pour_demo` returns. Saved to
    ``path`` when one is given.
    """
    from matplotlib.figure import Figure     # no pyplot: leaves the user's backend alone
    fig = Figure(figsize=(7, 5))
    ax = fig.subplots()
    plot_balls(sim.balls.pos, sim.balls.radius, color=report["displacement"] * 1e3, ax=ax,
               walls=[sim.walls.facets], label="displacement [mm]")
    ax.set_title(f"{len(sim.balls)} {'discs' if sim.dim == 2 else 'spheres'} poured into a "
                 f"box, t = {sim.time:.2f} s")
    fig.tight_layout()
    if path:
        fig.savefig(path, dpi=120)
    return fig


def collapse_figure(sim, result, path=None):
    """A figure like the paper's Fig. 8 (``granular collapse --plot``); returns it.

    Balls coloured by displacement, the initial column outline, the measured surface
    profile and the fitted inclination line; beside it the energy ledger over time.
    ``sim, result`` are what :func:`granular.scenes.collapse.run_collapse` returns.
    Saved to ``path`` when one is given.
    """
    from matplotlib.figure import Figure     # no pyplot: leaves the user's backend alone
    b = sim.balls
    fig = Figure(figsize=(14, 4.2))
    ax, ax_e = fig.subplots(1, 2, gridspec_kw=dict(width_ratios=[2.6, 1]))
    disp = result.get("displacement")
    plot_balls(b.pos, b.radius, color=None if disp is None else 1e3 * disp, ax=ax,
               cmap="jet", label="displacement [mm]", ylabel="z [m]")
    L, H = result["L"], result["H"]
    ax.plot([0, L, L], [H, H, 0], "k--", lw=1.2, label="initial column")
    x, h = result["profile_x"], result["profile_h"]
    front = result["length_m"]
    keep = x <= front
    ax.plot(x[keep], h[keep], color="magenta", lw=1.5, label="surface profile")
    slope, intercept, x0, x1 = result["fit"]
    if math.isfinite(slope):
        xs = np.array([x0, x1])
        ax.plot(xs, slope * xs + intercept, color="red", lw=2.0,
                label=f"inclination {result['angle_deg']:.1f}°")
    ax.axvline(front, color="grey", lw=1.0, ls=":", label=f"front {1e3 * front:.0f} mm")
    if result.get("S") is not None:
        ax.axvline(L + result["S"], color="k", lw=2.0)
    ax.set_xlim(0, max(1.5, 1.1 * front) if front > 0.8 else 1.0)
    ax.set_ylim(0, max(H, result["height_m"]) * 1.15)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"case {result['case']} ({result['dim']}D, {result['particles']} "
                 f"{grain_word(result)}): "
                 f"height {result['height_mm']:.0f} mm, length {result['length_mm']:.0f} mm")
    hist = np.array(result.get("energy_history") or [[0.0] * 10])
    if len(hist) > 1:
        t = hist[:, 0]
        ax_e.plot(t, hist[:, 3] - hist[0, 3], label="gravity (change)")
        ax_e.plot(t, hist[:, 1] + hist[:, 2], label="kinetic + rotational")
        ax_e.plot(t, hist[:, 5], label="friction + rolling loss")
        ax_e.plot(t, hist[:, 6], label="dashpot loss")
        ax_e.plot(t, hist[:, 9], "k:", label="balance residual")
        ax_e.set_xlabel("t [s]")
        ax_e.set_ylabel("energy [J]")
        ax_e.legend(fontsize=7)
        ax_e.set_title("energy ledger")
    fig.tight_layout()
    if path:
        fig.savefig(path, dpi=130)
    return fig


def fronts_figure(sweeps, path=None):
    """The deposit profiles of the timestep sweep over the reference's (the front);
    returns the figure (``granular bench --accuracy --plot``).

    ``sweeps`` is what :func:`granular.tools.bench_accuracy.collapse_sweeps` returns.
    Saved to ``path`` when one is given.
    """
    from matplotlib.figure import Figure     # no pyplot: leaves the user's backend alone
    fig = Figure(figsize=(8, 3.6))
    ax = fig.subplots()
    x, h = sweeps["reference"]["profile"]
    ax.plot(1e3 * x, 1e3 * h, "k-", lw=2.5, label="reference (safety 0.1)")
    for s, p in sweeps["dt"]:
        if "profile" in p:
            x, h = p["profile"]
            ax.plot(1e3 * x, 1e3 * h, lw=1.2, label=f"safety {s:g} (dt {p['dt']:.2g} s)")
    ax.set_xlim(0, 700)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("surface height [mm]")
    ax.set_title("2D case 1 deposit against the timestep")
    ax.legend(fontsize=8)
    fig.tight_layout()
    if path:
        fig.savefig(path, dpi=110)
    return fig
