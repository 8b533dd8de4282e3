"""Apply the contact law to every candidate pair: ball-ball and ball-facet kernels.

Each kernel computes one force (and moments) per pair into pair arrays, in parallel over
owner balls without races; :mod:`granular.motion` then gathers them per body. A kernel is
compiled per ``(dim, friction, rotation)`` so that a frictionless scene touches no shear
history and a scene without rotation never reads omega (see :func:`ball_ball_kernel`).
"""
import functools
import math

from .. import _vec as V
from .._jit import inline, pjit, prange
from ..geometry import closest_on_facet, facet_normal
from .linear import DP_N, DP_S, RR_FRIC, linear_law, stiffness
from .rolling import effective_radius, rolling_law

#: Two wall contacts of one ball and one wall are the same contact (a mesh seam) when the
#: second closest point lies within this fraction of R of the first contact's tangent plane.
SEAM_TOLERANCE = 1e-6


@inline
def relative_velocity(v_1, w_1, v_2, w_2, normal, arm_1, arm_2):
    """Velocity of body 2 relative to body 1 at the contact point (Eq. 6).

    The contact point is ``arm_1`` from body 1's centre along ``normal`` and ``arm_2``
    from body 2's centre against it: v_rel = (v2 + w2 x (-arm_2 n)) - (v1 + w1 x (arm_1 n)).
    In 2D its tangential part is Eq. (6)'s V^s = (v2 - v1).t - w2 arm_2 - w1 arm_1.
    Both spin terms share the normal: v_rel = v2 - v1 - (arm_1 w1 + arm_2 w2) x n.
    """
    return V.sub(V.sub(v_2, v_1),
                 V.cross(V.add(V.scale(w_1, arm_1), V.scale(w_2, arm_2)), normal))


@inline
def twisted(shear, normal, w_1, w_2, dt):
    """The stored shear force turned about the contact normal by the contact's mean spin
    about it, ((w_1 + w_2) / 2 . n) dt: PFC's second rotation of the shear force, so that
    a pair spinning rigidly about its line of centres carries its shear force along."""
    phi = 0.5 * V.dot(V.add(w_1, w_2), normal) * dt
    s, one_minus_c = _sin_versin(phi)
    return V.add(V.sub(shear, V.scale(shear, one_minus_c)),
                 V.add(V.scale(V.cross(normal, shear), s),
                       V.scale(normal, V.dot(normal, shear) * one_minus_c)))


#: Below this angle [rad] :func:`_sin_versin` uses its series, whose first omitted terms
#: (phi^9/9! and phi^10/10!) are under 1e-17 relative there: equal to libm's sin and cos.
SERIES_ANGLE = 0.03


@inline
def _sin_versin(phi):
    """(sin phi, 1 - cos phi). A step turns a contact by omega dt ~ 1e-4 rad, where the
    Taylor series is exact to round-off and far cheaper than calls to sin and cos."""
    if abs(phi) < SERIES_ANGLE:
        p2 = phi * phi
        s = phi * (1.0 - p2 * (1 / 6) * (1.0 - p2 * (1 / 20) * (1.0 - p2 * (1 / 42))))
        vers = 0.5 * p2 * (1.0 - p2 * (1 / 12) * (1.0 - p2 * (1 / 30) * (1.0 - p2 * (1 / 56))))
        return s, vers
    half = math.sin(0.5 * phi)
    return math.sin(phi), 2.0 * half * half         # 1 - cos without cancellation


@inline
def _synced(v, w, force, torque, mass, inertia, i, dt, dim, rotation):
    """Ball i's velocity and spin advanced half a step with its current force and moment:
    the estimate at the force's own time that books dashpot dissipation (``v_sync``)."""
    h = 0.5 * dt
    v_s = V.add(v, V.scale(V.load(force, i, dim), h / mass[i]))
    if not rotation:
        return v_s, V.ZERO
    return v_s, V.add(w, V.scale(V.load_angular(torque, i, dim), h / inertia[i]))


@functools.lru_cache(maxsize=None)
def ball_ball_kernel(dim, friction, rotation, rolling=False):
    """Compiled ball-ball force kernel for one dimension and feature set.

    The kernel implements Eqs. (1)-(10) for every pair of the half list::

        strain, e_slip, e_dash, worst = kernel(pos, vel, omega, radius, mass, inertia,
                                               force_now, torque_now, row_start, pair_j,
                                               shear, roll, law, dt, pair_force,
                                               torque_j, own_force, own_torque)

    ``pair_force[p]`` is the force on the other ball ``j`` (the owner ``i`` gets minus it)
    and ``torque_j[p]`` the moment on ``j``; the owner's own sums over its pairs go straight
    to ``own_force[i]``/``own_torque[i]`` (one thread owns row i, so no races, and the
    gather reads one row instead of a pair list). Returns the contact strain energy
    [J], the energy lost to slip and dashpots in this step [J] and the largest overlap
    ratio delta / min(R_i, R_j). ``roll`` holds the rolling moments when ``rolling``.
    """
    rolling = rolling and rotation and friction

    @pjit
    def ball_ball_forces(pos, vel, omega, radius, mass, inertia, force_now, torque_now,
                         row_start, pair_j, shear, roll, law, dt, pair_force, torque_j,
                         own_force, own_torque):
        n = pos.shape[0]
        strain = 0.0
        e_slip = 0.0
        e_dash = 0.0
        worst = 0.0
        for i in prange(n):
            x_i = V.load(pos, i, dim)
            v_i = V.load(vel, i, dim)
            w_i = V.load_angular(omega, i, dim) if rotation else V.ZERO
            f_own = V.ZERO
            m_own = V.ZERO
            for p in range(row_start[i], row_start[i + 1]):
                j = pair_j[p]
                d = V.sub(V.load(pos, j, dim), x_i)
                reach = radius[i] + radius[j]
                dist2 = V.dot(d, d)
                if dist2 >= reach * reach:
                    V.store(pair_force, p, V.ZERO, dim)
                    if friction:
                        V.store(shear, p, V.ZERO, dim)
                    if rolling:
                        V.store_angular(roll, p, V.ZERO, dim)
                    if rotation:
                        V.store_angular(torque_j, p, V.ZERO, dim)
                    continue
                dist = math.sqrt(dist2)                      # Eq. (1)
                delta = reach - dist                         # Eq. (2)
                normal = V.scale(d, 1.0 / dist)
                arm_i = radius[i] - 0.5 * delta              # Eq. (3): |x_C - x_i|
                arm_j = radius[j] - 0.5 * delta
                v_j = V.load(vel, j, dim)
                w_j = V.load_angular(omega, j, dim) if rotation else V.ZERO
                v_rel = relative_velocity(v_i, w_i, v_j, w_j, normal, arm_i, arm_j)
                v_sync = v_rel
                if law[DP_S] > 0.0:
                    v_si, w_si = _synced(v_i, w_i, force_now, torque_now, mass, inertia, i,
                                         dt, dim, rotation)
                    v_sj, w_sj = _synced(v_j, w_j, force_now, torque_now, mass, inertia, j,
                                         dt, dim, rotation)
                    v_sync = relative_velocity(v_si, w_si, v_sj, w_sj, normal, arm_i, arm_j)
                elif law[DP_N] > 0.0:
                    # only the normal part is needed, and spin adds nothing along n
                    dv = V.sub(V.scale(V.load(force_now, j, dim), 0.5 * dt / mass[j]),
                               V.scale(V.load(force_now, i, dim), 0.5 * dt / mass[i]))
                    v_sync = V.add(v_rel, V.scale(normal, V.dot(dv, normal)))
                kn, ks = stiffness(radius[i], radius[j], law, dim)
                m_eff = mass[i] * mass[j] / (mass[i] + mass[j])
                old = V.load(shear, p, dim) if friction else V.ZERO
                if friction and rotation and dim == 3:
                    old = twisted(old, normal, w_i, w_j, dt)
                force, new, fn, slip, dash = linear_law(normal, delta, v_rel, old, kn, ks,
                                                        m_eff, law, dt, friction, v_sync)
                V.store(pair_force, p, force, dim)           # Eq. (10): +F on j, -F on i
                f_own = V.sub(f_own, force)
                e_strain = 0.5 * fn * delta                      # fn = kn delta
                if friction:
                    V.store(shear, p, new, dim)
                    e_strain += 0.5 * V.dot(new, new) / ks
                if rotation:
                    n_x_f = V.cross(normal, force)
                    m_i = V.scale(n_x_f, -arm_i)                # Eq. (10)
                    m_j = V.scale(n_x_f, -arm_j)
                    if rolling:
                        m_r, e_roll, slip_roll = rolling_law(
                            normal, V.sub(w_j, w_i), V.load_angular(roll, p, dim), ks,
                            effective_radius(radius[i], radius[j]), fn, law[RR_FRIC], dt)
                        V.store_angular(roll, p, m_r, dim)
                        m_i = V.sub(m_i, m_r)
                        m_j = V.add(m_j, m_r)
                        e_strain += e_roll
                        slip += slip_roll
                    m_own = V.add(m_own, m_i)
                    V.store_angular(torque_j, p, m_j, dim)
                strain += e_strain
                e_slip += slip
                e_dash += dash
                worst = max(worst, delta / min(radius[i], radius[j]))
            V.store(own_force, i, f_own, dim)
            if rotation:
                V.store_angular(own_torque, i, m_own, dim)
        return strain, e_slip, e_dash, worst

    return ball_ball_forces


@functools.lru_cache(maxsize=None)
def ball_facet_kernel(dim, friction, rotation, rolling=False):
    """Compiled ball-facet force kernel (walls are body 2, the ball body 1).

    For each ball the candidate facets are tested (Eq. 1-2 with the closest point on the
    facet); of the touching ones, a contact whose closest point lies in the tangent plane
    of a closer contact of the same wall is the same contact seen from a neighbouring
    facet (a seam, edge or vertex) and is dropped, so a mesh never doubles a force.
    Shear history moves with the contact when it passes from one facet to the next.

    ``history[c]`` holds the shear force (dim columns), the rolling moment when
    ``rolling`` (1 column in 2D, 3 in 3D) and a was-active flag (last column).
    ``wall_force[c]`` is the force on the ball. Returns strain, slip and dashpot energies
    [J], the power of the walls on the balls [W] and the worst overlap ratio delta / R.
    """
    rolling = rolling and rotation and friction

    @pjit
    def ball_facet_forces(pos, vel, omega, radius, mass, inertia, force_now, torque_now,
                          wall_start, wall_facet, facets, facet_wall, wall_vel, history, law,
                          dt, point, dist_of, accepted, wall_force, wall_torque):
        n = pos.shape[0]
        flag = history.shape[1] - 1
        strain = 0.0
        e_slip = 0.0
        e_dash = 0.0
        power = 0.0
        worst = 0.0
        for i in prange(n):
            lo = wall_start[i]
            hi = wall_start[i + 1]
            if lo == hi:
                continue
            x = V.load(pos, i, dim)
            r = radius[i]
            for c in range(lo, hi):                          # narrow phase, Eqs. (1)-(2)
                q, _ = closest_on_facet(x, facets, wall_facet[c], dim)
                V.store(point, c, q, dim)
                dist_of[c] = V.norm(V.sub(q, x))
                accepted[c] = 0
            while True:                                      # closest first, seams once
                best = -1
                for c in range(lo, hi):
                    if accepted[c] == 0 and dist_of[c] < r and (
                            best < 0 or dist_of[c] < dist_of[best]):
                        best = c
                if best < 0:
                    break
                accepted[best] = 1
                q_b = V.load(point, best, dim)
                for a in range(lo, hi):
                    if accepted[a] != 1 or a == best:
                        continue
                    n_a = V.sub(V.load(point, a, dim), x)
                    gap = V.dot(V.sub(q_b, V.load(point, a, dim)), n_a) / V.norm(n_a)
                    if abs(gap) < SEAM_TOLERANCE * r:
                        accepted[best] = 2                   # same contact, other facet
                        break
            v = V.load(vel, i, dim)
            w = V.load_angular(omega, i, dim) if rotation else V.ZERO
            for c in range(lo, hi):
                if accepted[c] != 1:
                    continue
                f = wall_facet[c]
                q = V.load(point, c, dim)
                dist = dist_of[c]
                if dist > 0.0:
                    normal = V.scale(V.sub(q, x), 1.0 / dist)
                else:
                    normal = facet_normal(facets, f, dim)
                delta = r - dist                             # Eq. (2), ball-facet
                arm = r - 0.5 * delta                        # Eq. (3)
                v_wall = V.load(wall_vel, facet_wall[f], dim)
                v_rel = relative_velocity(v, w, v_wall, V.ZERO, normal, arm, 0.0)
                v_sync = v_rel
                if law[DP_S] > 0.0:
                    v_s, w_s = _synced(v, w, force_now, torque_now, mass, inertia, i, dt, dim,
                                       rotation)
                    v_sync = relative_velocity(v_s, w_s, v_wall, V.ZERO, normal, arm, 0.0)
                elif law[DP_N] > 0.0:
                    dv = V.scale(V.load(force_now, i, dim), -0.5 * dt / mass[i])
                    v_sync = V.add(v_rel, V.scale(normal, V.dot(dv, normal)))
                kn, ks = stiffness(r, -1.0, law, dim)
                src = c
                if history[c, flag] == 0.0:                  # contact moved across a seam
                    for s in range(lo, hi):
                        if accepted[s] != 1 and history[s, flag] > 0.0:
                            src = s
                            break
                old = V.load(history, src, dim) if friction else V.ZERO
                if friction and rotation and dim == 3:
                    old = twisted(old, normal, w, V.ZERO, dt)
                force, new, fn, slip, dash = linear_law(normal, delta, v_rel, old, kn, ks,
                                                        mass[i], law, dt, friction, v_sync)
                on_ball = V.scale(force, -1.0)               # Eq. (10): the wall gets +F
                V.store(wall_force, c, on_ball, dim)
                e_strain = 0.5 * fn * delta                  # fn = kn delta
                if rotation:
                    m_ball = V.scale(V.cross(normal, force), -arm)
                    if rolling:                              # the wall does not spin
                        m_r, e_roll, slip_roll = rolling_law(
                            normal, V.scale(w, -1.0), V.load_angular_at(history, src, dim, dim),
                            ks, effective_radius(r, -1.0), fn, law[RR_FRIC], dt)
                        V.store_angular_at(history, c, dim, m_r, dim)
                        m_ball = V.sub(m_ball, m_r)
                        e_strain += e_roll
                        slip += slip_roll
                    V.store_angular(wall_torque, c, m_ball, dim)
                if friction:
                    V.store(history, c, new, dim)
                    e_strain += 0.5 * V.dot(new, new) / ks
                strain += e_strain
                e_slip += slip
                e_dash += dash
                power += V.dot(on_ball, v_wall)
                worst = max(worst, delta / r)
            for c in range(lo, hi):
                if accepted[c] != 1:
                    V.store(wall_force, c, V.ZERO, dim)
                    if rotation:
                        V.store_angular(wall_torque, c, V.ZERO, dim)
                    for k in range(flag):
                        history[c, k] = 0.0
                    history[c, flag] = 0.0
                else:
                    history[c, flag] = 1.0
        return strain, e_slip, e_dash, power, worst

    return ball_facet_forces
