"""The energy ledger's residual is the scheme's error, second order in dt.

A velocity-Verlet step changes a ball's kinetic energy by the force's work over the drift,
the trapezoidal rule of the force at the step's two ends (plus a term that telescopes).
The ledger books each loss the same way: the slip loss as the mean of the slider's force at
the step's two ends over the slip, Hertz's stiffness change at the mean of the tangential
displacement's two ends, the dashpots' loss as their force times the velocity at its own
time. So the residual, what the books miss, falls as dt^2: halving dt divides it by 4.
Booking the slip at the end of the step (the Coulomb limit times the slip) misses the
change of mu F_n over the step, an error of first order: ratios near 2-3 on these scenes.

Each scene is a small box of balls thrown about at 0.3 m/s under gravity, with friction
and dashpots, run for the same simulated time at safety 0.5, 0.25 and 0.125.
"""
import numpy as np
import pytest

import granular as gr
from granular.scenes.pile import lattice_pile

SAFETIES = (0.5, 0.25, 0.125)
#: The residual's ratio at each halving of dt: 4 for second order. The scenes keep a small
#: first-order part of the scheme itself (the contact point moves in the step while the
#: shear increment takes it at the step's end; the stored shear force turns into the new
#: contact plane at the end): measured ratios 3.4-4.2 over seeds, against 2.1-2.9 when the
#: slip is booked at the step's end.
LOW, HIGH = 3.3, 4.8

LAWS = {
    "linear": gr.LinearModel(emod=1e6, fric=0.5, dp_nratio=0.1, dp_sratio=0.1),
    "hertz": gr.HertzModel(shear_modulus=1e8, poisson=0.3, fric=0.5, restitution=0.7),
}


def thrown_box(dim, seed=1, n=20, speed=0.3):
    """``n`` balls of :func:`lattice_pile` with random velocities (``speed`` per axis)."""
    pile = lattice_pile(dim, n, seed=seed)
    scene = gr.Scene(dim=dim)
    vel = np.random.default_rng(seed).normal(0.0, speed, (n, dim))
    scene.add_balls(pile.balls.pos, pile.balls.radius, density=1600.0, vel=vel)
    for wall in pile.walls:
        scene.add_wall(wall)
    return scene


def residuals(dim, model, time=0.05):
    out = []
    for safety in SAFETIES:
        sim = gr.Simulation(thrown_box(dim), model, safety=safety)
        sim.run(time=time)
        e = sim.energy()
        assert e["friction_loss"] > 0.05 * e["dashpot_loss"] > 0.0    # both at work
        out.append(e["residual"])
    return np.array(out)


@pytest.mark.parametrize("law", ["linear", "hertz"])
@pytest.mark.parametrize("dim", [2, 3], ids=["2d", "3d"])
def test_residual_falls_as_dt_squared(dim, law):
    model = LAWS[law]
    if dim == 3 and law == "hertz":            # a softer sphere: fewer steps in 3D
        model = model.replace(shear_modulus=1e7)
    res = residuals(dim, model)
    ratios = res[:-1] / res[1:]
    assert np.all((LOW < ratios) & (ratios < HIGH)), (res, ratios)
