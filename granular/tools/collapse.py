"""The ``granular collapse`` job: run a case, compare with the paper, save a Fig. 8 figure."""
import json
import math

import numpy as np

from ..scenes.collapse import CALIBRATED, default_model, format_table, run_collapse

#: The main job's defaults (see :data:`granular.scenes.collapse.CALIBRATED`).
DEFAULT_RR_FRIC = CALIBRATED["rr_fric"]
DEFAULT_RESTITUTION = CALIBRATED["restitution"]


def save_figure(sim, result, path):
    """A figure like the paper's Fig. 8: balls coloured by displacement, the initial
    column outline, the measured surface profile and the fitted inclination line."""
    from matplotlib.figure import Figure     # no pyplot: leaves the user's backend alone

    from ..viz import plot_balls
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
    ax.set_title(f"case {result['case']} ({result['dim']}D, {result['particles']} balls): "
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
    fig.savefig(path, dpi=130)


def json_record(result):
    """The JSON record of a run (SI plus *_mm / *_deg figures; no arrays)."""
    keys = ("case", "dim", "particles", "height_mm", "length_mm", "angle_deg",
            "baffle2_height_mm", "baffle2_angle_deg", "sim_time_s", "steps", "wall_s",
            "energy_residual", "end", "dt_s", "porosity", "L", "H", "S", "scale", "seed",
            "com_drop_mm", "model", "local_damping", "energy_history")
    out = {}
    for k in keys:
        if k in result:
            v = result[k]
            out[k] = v.item() if hasattr(v, "item") else v
    return out


def main(args):
    model = default_model(rr_fric=args.rr_fric, restitution=args.restitution)
    if args.fric is not None:
        model.fric = float(args.fric)
    sim, result = run_collapse(case=args.case, dim=args.dim, scale=args.scale,
                               length=None if args.length_mm is None else args.length_mm / 1e3,
                               height=None if args.height_mm is None else args.height_mm / 1e3,
                               seed=args.seed, model=model, local_damping=args.local_damping,
                               baffle_speed=args.baffle_speed, max_time=args.max_time,
                               progress=not args.quiet, threads=args.threads)
    print(f"granular collapse: case {result['case']}, {result['dim']}D, "
          f"{result['particles']} balls (porosity {result['porosity']:.3f}), L = "
          f"{1e3 * result['L']:.0f} mm, H = {1e3 * result['H']:.0f} mm"
          + (f", S = {1e3 * result['S']:.0f} mm" if result.get("S") else ""))
    print(f"  {model!r}, local damping {args.local_damping}")
    print(f"  ended by {result['end']} at t = {result['sim_time_s']:.2f} s, {result['steps']} steps"
          f" of dt = {result['dt_s']:.3g} s, wall {result['wall_s']:.1f} s, "
          f"energy residual {result['energy_residual']:.2e}")
    print(format_table(result))
    if args.plot:
        save_figure(sim, result, args.plot)
        print(f"figure saved to {args.plot}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(json_record(result), f, indent=2)
        print(f"results written to {args.json}")
    return 0
