"""The law of motion of a rigid clump, Eq. (11)–Eq. (14) with the inertia tensor.

Translation is the balls' velocity Verlet (Eq. (11)) for the centroid. Rotation solves
Euler's equations (Eq. (13)) in the form of angular momentum L (scene frame) and
orientation q (unit quaternion, body = principal axes -> scene), split as

    L(t + dt/2) = L(t) + M(t) dt/2                   half kick (the moment, scene frame)
    q(t + dt)   = free rotation of q over dt         at constant L: the gyroscopic part
    L(t + dt)   = L(t + dt/2) + M(t + dt) dt/2       second half kick

The free rotation is the symmetric splitting of Dullweber, Leimkuhler and McLachlan (J. Chem.
Phys. 107, 5840, 1997): rotations about the body axes 1, 2, 3, 2, 1 for dt/2, dt/2, dt,
dt/2, dt/2, each exact. It is second order, time reversible and symplectic, keeps |L| exact
to round-off (the rotations are orthogonal) and the kinetic energy of a free body bounded
(its error oscillates at O(dt^2) without drift: tests/test_clumps.py).

2D is the same code: L = (0, 0, L_z), so the axis-1 and axis-2 rotations are the identity
and q turns about z by L_z dt / I_z. The pebbles then follow the body:
x_p = x + q b_p, v_p = v + w x (q b_p), w_p = w, with w = q I^-1 q^T L.
"""
import math

from . import _vec as V
from ._jit import inline, kernel_factory, pjit, prange
from .motion import _damped


@inline
def rotate(q, v):
    """v turned by the unit quaternion q = (w, x, y, z)."""
    w, a, b, c = q
    tx = 2.0 * (b * v[2] - c * v[1])
    ty = 2.0 * (c * v[0] - a * v[2])
    tz = 2.0 * (a * v[1] - b * v[0])
    return (v[0] + w * tx + (b * tz - c * ty),
            v[1] + w * ty + (c * tx - a * tz),
            v[2] + w * tz + (a * ty - b * tx))


@inline
def unrotate(q, v):
    """v turned by the inverse of q (scene -> body)."""
    return rotate((q[0], -q[1], -q[2], -q[3]), v)


@inline
def _turn_about_axis(q, pi, k, angle):
    """The exact flow of the part of the free rotor about body axis k, for an angle:
    the body turns by +angle about its axis k (q <- q (x) rot_k), the body-frame
    momentum pi by -angle (so that L = q pi is unchanged)."""
    c = math.cos(angle)
    s = math.sin(angle)
    if k == 0:
        pi = (pi[0], c * pi[1] + s * pi[2], -s * pi[1] + c * pi[2])
    elif k == 1:
        pi = (c * pi[0] - s * pi[2], pi[1], s * pi[0] + c * pi[2])
    else:
        pi = (c * pi[0] + s * pi[1], -s * pi[0] + c * pi[1], pi[2])
    ch = math.cos(0.5 * angle)
    sh = math.sin(0.5 * angle)
    w, a, b, d = q
    if k == 0:
        q = (w * ch - a * sh, a * ch + w * sh, b * ch + d * sh, d * ch - b * sh)
    elif k == 1:
        q = (w * ch - b * sh, a * ch - d * sh, b * ch + w * sh, d * ch + a * sh)
    else:
        q = (w * ch - d * sh, a * ch + b * sh, b * ch - a * sh, d * ch + w * sh)
    return q, pi


@inline
def free_rotation(q, L, principal, dt, dim):
    """q after a free rotation over dt at constant angular momentum L (scene frame)."""
    pi = unrotate(q, L)
    if dim == 3:
        q, pi = _turn_about_axis(q, pi, 0, 0.5 * dt * pi[0] / principal[0])
        q, pi = _turn_about_axis(q, pi, 1, 0.5 * dt * pi[1] / principal[1])
    q, pi = _turn_about_axis(q, pi, 2, dt * pi[2] / principal[2])
    if dim == 3:
        q, pi = _turn_about_axis(q, pi, 1, 0.5 * dt * pi[1] / principal[1])
        q, pi = _turn_about_axis(q, pi, 0, 0.5 * dt * pi[0] / principal[0])
    s = 1.0 / math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return (q[0] * s, q[1] * s, q[2] * s, q[3] * s)


@inline
def angular_velocity(q, L, principal):
    """w = q I^-1 q^T L (scene frame)."""
    pi = unrotate(q, L)
    return rotate(q, (pi[0] / principal[0], pi[1] / principal[1], pi[2] / principal[2]))


@inline
def _load4(a, i):
    return (a[i, 0], a[i, 1], a[i, 2], a[i, 3])


@inline
def _load3(a, i):
    return (a[i, 0], a[i, 1], a[i, 2])


@inline
def _store3(a, i, v):
    a[i, 0] = v[0]
    a[i, 1] = v[1]
    a[i, 2] = v[2]


@inline
def _kick_one(clumps, c, alpha, dt_kick, dim, rotation):
    """Clump c's v and L advanced by its force and moment for dt_kick; returns
    (v, L, w, local-damping loss)."""
    _, vel, quat, momentum, omega, mass, principal, force, torque = clumps[:9]
    v = V.load(vel, c, dim)
    f = V.load(force, c, dim)
    L = _load3(momentum, c)
    m = _load3(torque, c)
    w = _load3(omega, c)
    fd = _damped(f, v, alpha) if alpha > 0.0 else f
    md = _damped(m, w, alpha) if alpha > 0.0 else m
    v_new = V.add(v, V.scale(fd, dt_kick / mass[c]))
    loss = -V.dot(V.sub(fd, f), V.scale(V.add(v, v_new), 0.5)) * dt_kick
    if not rotation:
        return v_new, L, w, loss
    L_new = V.add(L, V.scale(md, dt_kick))
    w_new = angular_velocity(_load4(quat, c), L_new, _load3(principal, c))
    loss -= V.dot(V.sub(md, m), V.scale(V.add(w, w_new), 0.5)) * dt_kick
    return v_new, L_new, w_new, loss


@inline
def _follow(clumps, c, balls, x, v, w, q, dim, rotation):
    """Place clump c's pebbles on the body; returns the largest squared displacement
    of a pebble since the last neighbour build (the ``pos_at_build`` of ``balls``)."""
    start, pebble_ball, pebble_body = clumps[9], clumps[10], clumps[11]
    pos, vel, spin, pos_at_build = balls
    moved2 = 0.0
    for k in range(start[c], start[c + 1]):
        p = pebble_ball[k]
        r = rotate(q, _load3(pebble_body, k))
        xp = V.add(x, r)
        V.store(pos, p, xp, dim)
        V.store(vel, p, V.add(v, V.cross(w, r)), dim)
        if rotation:
            V.store_angular(spin, p, w, dim)
        d = V.sub(xp, V.load(pos_at_build, p, dim))
        d2 = V.dot(d, d)
        moved2 = max(moved2, d2 if d2 < math.inf else math.inf)
    return moved2


@kernel_factory
def clump_kernels(dim, rotation):
    """Compiled ``(kick_and_drift, gather_and_kick)`` of the clumps, for one dimension.

    ``clumps`` is the tuple of :meth:`granular.clumps.Clumps.arrays`, ``balls`` the balls'
    (the pebbles are balls: the clump kernels write their pos, vel and omega).
    """

    @pjit
    def kick_and_drift(clumps, balls, alpha, dt):
        """v(t + dt/2), L(t + dt/2), x(t + dt), q(t + dt), the pebbles placed. Returns the
        damping loss [J] and the largest pebble displacement since the last build [m]."""
        pos, vel, quat, momentum, omega, _, principal = clumps[:7]
        n = pos.shape[0]
        loss = 0.0
        moved2 = 0.0
        for c in prange(n):
            v, L, w, lost = _kick_one(clumps, c, alpha, 0.5 * dt, dim, rotation)
            loss += lost
            x = V.add(V.load(pos, c, dim), V.scale(v, dt))
            q = _load4(quat, c)
            if rotation:
                q = free_rotation(q, L, _load3(principal, c), dt, dim)
                w = angular_velocity(q, L, _load3(principal, c))
            V.store(pos, c, x, dim)
            V.store(vel, c, v, dim)
            _store3(momentum, c, L)
            _store3(omega, c, w)
            for k in range(4):
                quat[c, k] = q[k]
            moved2 = max(moved2, _follow(clumps, c, balls, x, v, w, q, dim, rotation))
        return loss, math.sqrt(moved2)

    @pjit
    def gather_and_kick(clumps, balls, gravity, alpha, dt_kick, dt_full):
        """Sum each pebble's contact force and moment (about the centroid, Eq. (10))
        onto its clump with the clump's weight, then advance v and L by dt_kick (0: only
        gather). Returns the damping loss [J] and a bound on the next step / radius."""
        pos, vel, quat, momentum, omega, mass, _, force, torque = clumps[:9]
        start, pebble_ball, reach, smallest = clumps[9], clumps[10], clumps[12], clumps[13]
        ball_pos, ball_vel, ball_spin, ball_force, ball_torque, ball_mass = balls
        g = V.load(gravity.reshape(1, gravity.shape[0]), 0, dim)
        n = pos.shape[0]
        loss = 0.0
        step = 0.0
        for c in prange(n):
            x = V.load(pos, c, dim)
            f = V.scale(g, mass[c])
            m = V.ZERO
            for k in range(start[c], start[c + 1]):
                p = pebble_ball[k]
                f_p = V.sub(V.load(ball_force, p, dim), V.scale(g, ball_mass[p]))
                f = V.add(f, f_p)
                if rotation:
                    r = V.sub(V.load(ball_pos, p, dim), x)
                    m = V.add(m, V.add(V.load_angular(ball_torque, p, dim), V.cross(r, f_p)))
            V.store(force, c, f, dim)
            _store3(torque, c, m)
            v, L, w, lost = _kick_one(clumps, c, alpha, dt_kick, dim, rotation)
            loss += lost
            V.store(vel, c, v, dim)
            _store3(momentum, c, L)
            _store3(omega, c, w)
            for k in range(start[c], start[c + 1]):
                p = pebble_ball[k]
                r = V.sub(V.load(ball_pos, p, dim), x)
                V.store(ball_vel, p, V.add(v, V.cross(w, r)), dim)
                if rotation:
                    V.store_angular(ball_spin, p, w, dim)
            a = V.norm(V.scale(f, 0.5 * dt_full / mass[c]))
            step = max(step, (V.norm(v) + V.norm(w) * reach[c] + a) * dt_full / smallest[c])
        return loss, step

    return kick_and_drift, gather_and_kick


__all__ = ["clump_kernels", "rotate", "unrotate", "free_rotation", "angular_velocity"]
