"""Deactivation of resting balls (opt-in): compute only what a scene needs.

A ball that has moved slower than ``speed`` for ``after`` seconds, while every neighbour
(every candidate within the skin) is slow or asleep and no wall near it moves, falls
asleep:

* its velocity and spin are set to zero (their small kinetic energy is booked as
  damping loss) and the law of motion holds it still;
* a contact between two sleeping balls is not evaluated: it keeps its force, its
  moments, its history and its strain energy (the moment on its owner and the strain
  energy in two more history columns), so every ball's total force stays whole.

A sleeping ball wakes when a neighbour moves at ``speed`` or faster, a wall near it
moves, a wall is removed or :meth:`Sleep.wake` is called; it starts again from rest with
the force of its present contacts. Speeds are ``|v| + |omega| R`` (the fastest point of
the ball). Contacts with walls are always evaluated.
"""
import dataclasses
import math

import numpy as np

from . import _vec as V
from ._jit import inline, pjit, prange
from .contact.state import owners_of
from .errors import InputError

AWAKE, ASLEEP = 0, 1


@dataclasses.dataclass(frozen=True)
class Deactivation:
    """When a resting ball falls asleep (see the module docstring).

    Parameters
    ----------
    speed : float, optional
        Rest speed [m/s]: below it a ball counts as at rest. Default: 1 % of
        sqrt(g R_mean) (about 3 mm/s for the collapse's spheres at radii x 2).
    after : float
        How long [s] a ball and its neighbours must stay at rest before it sleeps.
    """

    speed: float = None
    after: float = 0.01

    def __post_init__(self):
        if self.speed is not None and not (math.isfinite(float(self.speed))
                                           and float(self.speed) > 0.0):
            raise InputError(f"Deactivation: speed={self.speed} must be a positive speed "
                             "[m/s] (or None for 1 % of sqrt(g R_mean)).")
        if not (math.isfinite(float(self.after)) and float(self.after) >= 0.0):
            raise InputError(f"Deactivation: after={self.after} must be a duration >= 0 [s].")

    def rest_speed(self, balls, gravity):
        """The rest speed [m/s] for these balls under ``gravity`` [m/s^2]."""
        if self.speed is not None:
            return float(self.speed)
        g = float(np.linalg.norm(gravity))
        if g == 0.0:
            raise InputError("Deactivation: without gravity there is no default rest speed; "
                             "give Deactivation(speed=...) [m/s].")
        return 0.01 * math.sqrt(g * float(np.mean(balls.radius)))

    def start(self, balls, gravity, dt):
        """The running state of this rule for a simulation (:class:`Sleep`)."""
        return Sleep(self.rest_speed(balls, gravity), max(int(math.ceil(self.after / dt)), 1),
                     balls.fixed)


@inline
def _stirred(i, state, slow, near):
    """True when a wall near ball i moves or a neighbour that is not asleep moved at the
    rest speed or faster in the last step. ``near`` = (row_start, pair_j, other_start,
    other_pair, owner, wall_start, wall_facet, facet_wall, wall_vel)."""
    row_start, pair_j, other_start, other_pair, owner, wall_start, wall_facet, facet_wall, \
        wall_vel = near
    stirred = False
    for c in range(wall_start[i], wall_start[i + 1]):
        w = facet_wall[wall_facet[c]]
        for k in range(wall_vel.shape[1]):
            stirred |= wall_vel[w, k] != 0.0
    for p in range(row_start[i], row_start[i + 1]):
        j = pair_j[p]
        stirred |= (state[j] != ASLEEP) & (slow[j] == 0)
    for q in range(other_start[i], other_start[i + 1]):
        j = owner[other_pair[q]]
        stirred |= (state[j] != ASLEEP) & (slow[j] == 0)
    return stirred


@pjit
def _next_states(state, slow, new_state, new_slow, held, rule, near, balls):
    """One step of the sleep states: from ``state`` and ``slow``, read for every ball and
    its neighbours, into ``new_state``, ``new_slow`` and ``held`` (the balls the law of
    motion holds), written only for each ball itself (so the result does not depend on
    the order or the threads). ``rule`` = (rest speed [m/s], steps at rest before
    sleep). The newly asleep stop; returns their kinetic energy [J]. (The arrays are
    separate arguments: numba 0.68 lost writes to arrays unpacked from a tuple argument
    here.)"""
    limit, need = rule
    _, vel, omega, radius, mass, inertia, fixed, _, _ = balls
    n, dim = vel.shape
    stopped = 0.0
    for i in prange(n):
        s = state[i]
        if fixed[i]:
            t = AWAKE
        elif s == ASLEEP:
            t = AWAKE if _stirred(i, state, slow, near) else ASLEEP
        else:
            t = ASLEEP if slow[i] >= need and not _stirred(i, state, slow, near) else AWAKE
        v = V.load(vel, i, dim)
        w = V.load_angular(omega, i, dim)
        if t == ASLEEP and s != ASLEEP:
            stopped += 0.5 * (mass[i] * V.dot(v, v) + inertia[i] * V.dot(w, w))
            V.store(vel, i, V.ZERO, dim)
            V.store_angular(omega, i, V.ZERO, dim)
        if t == ASLEEP:
            new_slow[i] = slow[i]
        elif s == ASLEEP:            # woken from rest: it counts again from one step
            new_slow[i] = 1
        else:
            speed = V.norm(v) + V.norm(w) * radius[i]
            new_slow[i] = slow[i] + 1 if speed < limit else 0
        new_state[i] = t
        held[i] = fixed[i] | (t == ASLEEP)
    return stopped


class Sleep:
    """The sleep state of one simulation's balls: ``state`` (0 awake, 1 asleep), ``slow``
    (the steps each has been at rest) and ``held`` (the balls the law of motion holds:
    fixed as of the last update, or asleep). Two sets of arrays take turns, the last
    step's read, the next one's written."""

    def __init__(self, limit, need, fixed):
        self.rule = (float(limit), int(need))
        n = fixed.shape[0]
        self._start(fixed, np.zeros(n, dtype=np.uint8), np.zeros(n, dtype=np.int64))

    def _start(self, fixed, state, slow):
        n = state.shape[0]
        self._sets = [(state, slow, fixed | (state == ASLEEP)),
                      (np.zeros(n, dtype=np.uint8), np.zeros(n, dtype=np.int64),
                       np.zeros(n, dtype=np.bool_))]
        self._owner = (None, None)

    state = property(lambda self: self._sets[0][0])
    slow = property(lambda self: self._sets[0][1])
    held = property(lambda self: self._sets[0][2])

    @property
    def asleep(self):
        """True for each ball asleep now."""
        return self.state == ASLEEP

    def wake(self, fixed, balls=None):
        """Wake the sleeping balls (all, or the indices ``balls``) before the next step;
        ``fixed`` is the balls' fixity flags."""
        index = slice(None) if balls is None else np.asarray(balls)
        woken = self.state[index] == ASLEEP
        self.state[index] = AWAKE
        self.slow[index] = np.where(woken, 1, self.slow[index])
        self._sets[0] = (self.state, self.slow, fixed | (self.state == ASLEEP))

    def renumber(self, keep, fixed):
        """Balls were removed (``keep`` False): the rest keep their state; ``fixed`` is
        the remaining balls' flags."""
        self._start(fixed, self.state[keep], self.slow[keep])

    def update(self, balls, pairs, facets, walls):
        """After a cycle: put to sleep, wake and count the resting steps. Returns the
        kinetic energy [J] of the balls put to sleep."""
        _, facet_wall, wall_vel = walls.arrays()
        near = (pairs.row_start, pairs.other, pairs.other_start, pairs.other_pair,
                self._owners(pairs.row_start), facets.row_start, facets.facet, facet_wall,
                wall_vel)
        now, after = self._sets
        stopped = _next_states(now[0], now[1], *after, self.rule, near, balls.arrays())
        self._sets.reverse()
        return stopped

    def _owners(self, row_start):
        if self._owner[0] is not row_start:
            self._owner = (row_start, owners_of(row_start))
        return self._owner[1]


__all__ = ["Deactivation", "Sleep", "AWAKE", "ASLEEP"]
