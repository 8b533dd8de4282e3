"""The model domain: balls that leave it stop the run or are removed, and values that
stop meaning anything (NaN, inf) stop the run."""
import math
import warnings

import numpy as np

from ._jit import pjit, prange
from .errors import DomainError, InputError, StabilityError


@pjit
def _count_bad(pos, vel, lo, hi):
    """(balls with a NaN or inf position or velocity, balls outside [lo, hi]) in one pass."""
    n, dim = pos.shape
    bad = 0
    out = 0
    for i in prange(n):
        finite = True
        away = False
        for k in range(dim):
            finite &= math.isfinite(pos[i, k]) and math.isfinite(vel[i, k])
            away |= (pos[i, k] < lo[k]) | (pos[i, k] > hi[k])
        bad += not finite
        out += away and finite
    return bad, out


def outside(pos, domain):
    """Indices of the balls outside the box ``domain = (lo, hi)`` [m]."""
    lo, hi = domain
    return np.flatnonzero(np.any((pos < lo) | (pos > hi), axis=1))


def check_balls(sim):
    """At a neighbour rebuild: stop on NaN or inf (:func:`check_finite`), then handle the
    balls that left the domain (:func:`handle_exits`). One compiled pass finds whether
    there are any; the numpy checks run only when there are."""
    bad, out = _count_bad(sim.balls.pos, sim.balls.vel, *sim.domain)
    if bad:
        check_finite(sim.balls, sim.time)
    if out:
        handle_exits(sim)


def check_start(balls, domain):
    """Refuse balls that start outside the domain."""
    out = outside(balls.pos, domain)
    if out.size:
        raise InputError(f"Simulation: balls {out[:10].tolist()} start outside the "
                         f"model domain {domain}; move them or pass "
                         "Scene(domain=(lo, hi)).")


def check_finite(balls, time):
    """Stop the run on NaN or inf positions or velocities."""
    ok = np.all(np.isfinite(balls.pos), axis=1) & np.all(np.isfinite(balls.vel), axis=1)
    if not np.all(ok):
        bad = np.flatnonzero(~ok)
        raise StabilityError(f"t={time:.6g} s: balls {bad[:10].tolist()} have NaN "
                             "or inf position or velocity; the run became unstable. "
                             "Reduce dt or check the inputs.")


def handle_exits(sim):
    """Balls outside ``sim.domain``: a :class:`DomainError` (``on_exit='error'``), or
    removed, their energy booked and every contact state renumbered (``'remove'``)."""
    out = outside(sim.balls.pos, sim.domain)
    if out.size == 0:
        return
    if len(sim.clumps):                                  # a clump leaves whole
        out = sim.clumps.whole(out)
    if sim.on_exit == "error":
        raise DomainError(
            f"t={sim.time:.6g} s: balls {out[:10].tolist()} ({out.size} in all) left the "
            f"model domain {sim.domain}. Enlarge Scene(domain=...), close the box, or "
            "use Simulation(on_exit='remove').")
    sim.ledger.book_removed(sim.balls, out)
    sim.removed.append((sim.time, out.copy()))
    warnings.warn(f"t={sim.time:.6g} s: removed {out.size} balls that left the model "
                  f"domain (ids {out[:10].tolist()} in the numbering before removal).",
                  stacklevel=4)
    keep = np.ones(len(sim.balls), dtype=bool)
    keep[out] = False
    for state in (sim.ball_contacts, sim.facet_contacts):
        if state.arrays is not None:
            state.renumber(keep)
    if len(sim.bonds):
        sim.ledger.totals["removed"] += sim.bonds.renumber(keep)
    sim.balls.keep(keep)
    if len(sim.clumps):
        sim.clumps.renumber(keep, sim.balls)
    if sim.sleep is not None:
        sim.sleep.renumber(keep, sim.balls.fixed)
