"""The law of motion, Eq. (11)–Eq. (14), integrated by centred differences.

Written in velocity-Verlet form, which is the same scheme as PFC's leapfrog (identical
positions) but keeps velocities synchronised with positions at the end of every cycle::

    v(t + dt/2) = v(t) + a(t) dt/2          first half kick   (Eq. (11), Eq. (13), Eq. (14))
    x(t + dt)   = x(t) + v(t + dt/2) dt     drift
    ... contact detection and forces at x(t + dt) ...
    v(t + dt)   = v(t + dt/2) + a(t + dt) dt/2   second half kick

Translation (Eq. (11)): m a = F + m g. Rotation (Eq. (12)–Eq. (14)): balls have isotropic inertia
I = beta m R^2 (beta = 1/2 disc, 2/5 sphere), so Euler's equations (Eq. (13)) lose their
gyroscopic terms and reduce to I dw/dt = M in both dimensions.

Local damping (PFC): each force component gets ``-alpha |F_k| sign(v_k)``.
"""
import math

import numpy as np

from . import _vec as V
from ._jit import inline, kernel_factory, pjit, prange
from .errors import StabilityError


@inline
def _damped(f, v, alpha):
    """Add PFC's local damping force -alpha |F_k| sign(v_k) to each component of f."""
    return (f[0] - alpha * abs(f[0]) * math.copysign(1.0, v[0]) * (v[0] != 0.0),
            f[1] - alpha * abs(f[1]) * math.copysign(1.0, v[1]) * (v[1] != 0.0),
            f[2] - alpha * abs(f[2]) * math.copysign(1.0, v[2]) * (v[2] != 0.0))


@inline
def _kick_one(balls, i, alpha, dt_kick, dt_full, dim, rotation):
    """Ball i's velocity (and spin) advanced by ``a dt_kick`` (Eq. (11)–Eq. (14)), stored;
    returns (new velocity, damping loss, fixity work, step bound / radius)."""
    _, vel, omega, radius, mass, inertia, fixed, force, torque = balls
    v = V.load(vel, i, dim)
    f = V.load(force, i, dim)
    w = V.load_angular(omega, i, dim) if rotation else V.ZERO
    mo = V.load_angular(torque, i, dim) if rotation else V.ZERO
    if fixed[i]:                                         # held velocity
        # code 2: a pebble, which its clump moves (and books): no fixity work
        work = -(V.dot(f, v) + V.dot(mo, w)) * dt_kick if fixed[i] == 1 else 0.0
        return v, 0.0, work, V.norm(v) * dt_full / radius[i]
    if alpha > 0.0:
        fd = _damped(f, v, alpha)
        md = _damped(mo, w, alpha) if rotation else V.ZERO
    else:
        fd = f
        md = mo
    v_new = V.add(v, V.scale(fd, dt_kick / mass[i]))      # Eq. (11)
    V.store(vel, i, v_new, dim)
    loss = 0.0
    if alpha > 0.0:
        v_mid = V.scale(V.add(v, v_new), 0.5)
        loss -= V.dot(V.sub(fd, f), v_mid) * dt_kick
    if rotation:
        w_new = V.add(w, V.scale(md, dt_kick / inertia[i]))  # Eq. (12)–Eq. (14)
        V.store_angular(omega, i, w_new, dim)
        if alpha > 0.0:
            w_mid = V.scale(V.add(w, w_new), 0.5)
            loss -= V.dot(V.sub(md, mo), w_mid) * dt_kick
    a = V.norm(V.scale(f, 0.5 * dt_full / mass[i]))
    return v_new, loss, 0.0, (V.norm(v_new) + a) * dt_full / radius[i]


@kernel_factory
def motion_kernels(dim, rotation):
    """Compiled ``(gather, kick, kick_and_drift)`` kernels for one dimension.

    ``gather`` sums the pair and facet forces on each ball into ``force``/``torque``
    (Eq. (10), one body owns each sum, so the parallel loop has no races) and adds gravity.
    ``kick`` advances velocities by ``a dt_kick`` (Eq. (11)–Eq. (14)), returning the energy taken
    by local damping and the work of fixity constraints [J], and a bound on the next
    step's length relative to each radius. ``kick_and_drift`` is the first half kick
    with the drift in the same pass: it moves the balls and returns the damping loss,
    the fixity work and the largest displacement since the last neighbour build [m].
    """

    @pjit
    def gather(balls, gravity, pairs, facets):
        _, _, _, _, mass, _, _, force, torque = balls      # unpacked: see contact.forces
        _, _, _, pair_force, torque_j, own_force, own_torque, other_start, other_pair = pairs
        wall_start, _, _, _, _, _, wall_force, wall_torque = facets
        n = force.shape[0]
        g = V.load(gravity.reshape(1, gravity.shape[0]), 0, dim)
        for i in prange(n):
            # Eq. (11): body force m g, plus what the force kernel summed over i's own pairs
            f = V.add(V.scale(g, mass[i]), V.load(own_force, i, dim))
            m = V.load_angular(own_torque, i, dim) if rotation else V.ZERO
            for q in range(other_start[i], other_start[i + 1]):
                p = other_pair[q]                            # i is the other ball: +F
                f = V.add(f, V.load(pair_force, p, dim))
                if rotation:
                    m = V.add(m, V.load_angular(torque_j, p, dim))
            for c in range(wall_start[i], wall_start[i + 1]):
                f = V.add(f, V.load(wall_force, c, dim))
                if rotation:
                    m = V.add(m, V.load_angular(wall_torque, c, dim))
            V.store(force, i, f, dim)
            if rotation:
                V.store_angular(torque, i, m, dim)

    @pjit
    def kick(balls, alpha, dt_kick, dt_full):
        n = balls[1].shape[0]
        damping_loss = 0.0
        fixity_work = 0.0
        step = 0.0
        for i in prange(n):
            _, loss, work, bound = _kick_one(balls, i, alpha, dt_kick, dt_full, dim, rotation)
            damping_loss += loss
            fixity_work += work
            step = max(step, bound)
        return damping_loss, fixity_work, step

    @pjit
    def kick_and_drift(balls, alpha, dt, pos_at_build):
        """The first half kick and the drift in one pass over the balls: v(t + dt/2),
        x(t + dt). Returns the damping loss, the fixity work and the largest displacement
        since the last neighbour build [m] (inf on NaN)."""
        pos = balls[0]
        n = pos.shape[0]
        damping_loss = 0.0
        fixity_work = 0.0
        moved2 = 0.0
        for i in prange(n):
            v, loss, work, _ = _kick_one(balls, i, alpha, 0.5 * dt, dt, dim, rotation)
            damping_loss += loss
            fixity_work += work
            x = V.add(V.load(pos, i, dim), V.scale(v, dt))
            V.store(pos, i, x, dim)
            d = V.sub(x, V.load(pos_at_build, i, dim))
            d2 = V.dot(d, d)
            if not d2 < math.inf:                            # NaN or inf: force a check
                d2 = math.inf
            moved2 = max(moved2, d2)
        return damping_loss, fixity_work, math.sqrt(moved2)

    return gather, kick, kick_and_drift


class LawOfMotion:
    """The law of motion as two stages of the cycle: Eq. (11)–Eq. (14) by velocity Verlet.

    :meth:`half_kick_and_drift` gives v(t + dt/2) and x(t + dt); :meth:`complete` gathers
    the contact forces at x(t + dt) and gives v(t + dt). Before a step, the step's length
    is bounded from v and F (``max_step``, a fraction of each radius): a step that could
    tunnel through a contact is refused with the state kept.
    """

    def __init__(self, dim, rotation, local_damping, max_step, clumps=None, bonds=None):
        self.gather, self.kick, self.kick_and_drift = motion_kernels(dim, rotation)
        self.local_damping = local_damping
        self.max_step = max_step
        #: The clumps (:class:`~granular.clumps.Clumps`), None when the scene has none:
        #: their pebbles are held in the balls' kernels and moved by their clump's.
        self.clumps = clumps if clumps is not None and len(clumps) else None
        #: The clusters' bonds (:class:`~granular.contact.bond.Bonds`), added to the sums.
        self.bonds = bonds if bonds is not None and len(bonds) else None
        #: Bound on the next step's length / radius, from the last kick.
        self.next_step = 0.0

    def half_kick_and_drift(self, balls, pos_at_build, dt, time, ledger, held=None):
        """v(t + dt/2), x(t + dt). Returns the largest displacement since the last
        neighbour build [m]. ``held`` (optional): the balls to hold still, in place of
        ``balls.fixed`` (the fixed and the sleeping ones, see :mod:`granular.sleep`)."""
        if self.next_step > self.max_step:
            i = int(np.argmax(np.linalg.norm(balls.vel, axis=1) / balls.radius))
            raise StabilityError(
                f"t={time:.6g} s: the next step would move ball {i} by "
                f"{self.next_step:.2f} of its radius (limit {self.max_step}); contacts "
                f"could be missed or tunnelled. Reduce dt (now {dt:.3g} s) or the speeds; "
                "the state is kept at this time.")
        clumps = self.clumps
        loss, work, moved = self.kick_and_drift(
            _holding(balls.arrays(), clumps.hold if clumps else held),
            self.local_damping, dt, pos_at_build)
        ledger.book_motion(loss, work)
        if clumps:
            loss, moved_pebble = clumps.kick_and_drift(balls, pos_at_build,
                                                       self.local_damping, dt)
            ledger.book_motion(loss, 0.0)
            moved = max(moved, moved_pebble)
        return moved

    def complete(self, balls, gravity, pairs, facets, dt, ledger, held=None):
        """F(t + dt) gathered per body with gravity (Eq. (10), Eq. (11)), then v(t + dt)."""
        arrays = _holding(balls.arrays(), self.clumps.hold if self.clumps else held)
        self.gather(arrays, gravity, pairs, facets)
        if self.bonds:
            self.bonds.add_to_balls(balls)
        loss, work, self.next_step = self.kick(arrays, self.local_damping, 0.5 * dt, dt)
        ledger.book_motion(loss, work)
        if self.clumps:
            loss, step = self.clumps.gather_and_kick(balls, gravity, self.local_damping,
                                                     0.5 * dt, dt)
            ledger.book_motion(loss, 0.0)
            self.next_step = max(self.next_step, step)

    def gather_all(self, balls, gravity, pairs, facets, dt):
        """The forces of the start gathered onto balls and clumps (no kick) and the
        bound on the first step."""
        self.gather(balls.arrays(), gravity, pairs, facets)
        if self.bonds:
            self.bonds.add_to_balls(balls)
        self.next_step = self.step_bound(balls, dt)
        if self.clumps:
            _, step = self.clumps.gather_and_kick(balls, gravity, 0.0, 0.0, dt)
            self.next_step = max(self.next_step, step)

    def step_bound(self, balls, dt):
        """Bound on the next step's length / radius from v and F now (as the kick does)."""
        accel = np.linalg.norm(balls.force, axis=1) / balls.mass
        accel[balls.fixed] = 0.0
        if self.clumps:                                      # the clumps' bound is theirs
            accel[self.clumps.pebble_ball] = 0.0
        speed = np.linalg.norm(balls.vel, axis=1)
        return float(np.max((speed + 0.5 * dt * accel) * dt / balls.radius))


def _holding(arrays, held):
    """The ball arrays with ``held`` in place of ``fixed`` (unchanged when None)."""
    return arrays if held is None else arrays[:6] + (held,) + arrays[7:]
