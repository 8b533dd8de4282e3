"""The per-contact sequence, written once for every kind of contact.

Given a contact's geometry (normal, overlap and the lever arms of Eq. (3)) and its two
bodies, :func:`resolve` runs the steps that every contact takes, whatever its kind
(ball-ball or ball-facet) and its law:

1. relative velocity at the contact point (Eq. (6));
2. the synchronised relative velocity that books dashpot losses (only with a dashpot);
3. the law's response (:func:`granular.contact.law.respond`: its sub-models normal,
   damping, tangential, rolling in that fixed order, Eq. (4)–Eq. (9));
4. the moments of the contact force about both centres (Eq. (10)).

A ball is a tuple ``(index, v, w, r)`` of its index in the ball arrays, velocity, spin
(3-vectors) and radius; a wall, always body 2, is ``(v, w, r)`` with no index (it has
no mass), no spin and ``r = -1``. Which one body 2 is, is known when the kernel is
compiled (``len(two)``), so the ball-facet kernel carries no ball-pair code.
"""
from collections import namedtuple

from .. import _vec as V
from .._jit import inline, inline_any_law
from .law import respond

#: One contact as the law sees it (3-vectors and floats; ``r_2 < 0`` marks a facet).
#: ``v_centres`` is body 2's velocity minus body 1's over the step's drift (no spin): the
#: positions one step ago were x - v dt, which a law may need to book energy exactly.
Contact = namedtuple("Contact", "normal delta v_rel v_sync w_1 w_2 r_1 r_2 m_eff v_centres")


@inline
def relative_velocity(v_1, w_1, v_2, w_2, normal, arm_1, arm_2):
    """Velocity of body 2 relative to body 1 at the contact point (Eq. (6)).

    The contact point is ``arm_1`` from body 1's centre along ``normal`` and ``arm_2``
    from body 2's centre against it: v_rel = (v2 + w2 x (-arm_2 n)) - (v1 + w1 x (arm_1 n)).
    In 2D its tangential part is Eq. (6)'s V^s = (v2 - v1).t - w2 arm_2 - w1 arm_1.
    Both spin terms share the normal: v_rel = v2 - v1 - (arm_1 w1 + arm_2 w2) x n.
    """
    return V.sub(V.sub(v_2, v_1),
                 V.cross(V.add(V.scale(w_1, arm_1), V.scale(w_2, arm_2)), normal))


@inline
def synced(v, w, bodies, i, dt, dim, rotation):
    """Ball i's velocity and spin advanced half a step with its current force and moment:
    the estimate at the force's own time that books dashpot dissipation (``v_sync``)."""
    mass, inertia, force_now, torque_now = bodies
    h = 0.5 * dt
    v_s = V.add(v, V.scale(V.load(force_now, i, dim), h / mass[i]))
    if not rotation:
        return v_s, V.ZERO
    return v_s, V.add(w, V.scale(V.load_angular(torque_now, i, dim), h / inertia[i]))


@inline_any_law
def synced_velocity(law, v_rel, normal, arms, one, two, bodies, dt, dim, rotation):
    """v_rel estimated at the force's own time (half a step on), where a dashpot needs it."""
    if law.dp_sratio > 0.0:
        v_s1, w_s1 = synced(one[1], one[2], bodies, one[0], dt, dim, rotation)
        if len(two) == 3:                                    # a wall
            v_s2, w_s2 = two[0], two[1]
        else:
            v_s2, w_s2 = synced(two[1], two[2], bodies, two[0], dt, dim, rotation)
        return relative_velocity(v_s1, w_s1, v_s2, w_s2, normal, arms[0], arms[1])
    if law.dp_nratio > 0.0:
        # only the normal part is needed, and spin adds nothing along n
        mass, _, force_now, _ = bodies
        i = one[0]
        if len(two) == 3:                                    # a wall
            dv = V.scale(V.load(force_now, i, dim), -0.5 * dt / mass[i])
        else:
            j = two[0]
            dv = V.sub(V.scale(V.load(force_now, j, dim), 0.5 * dt / mass[j]),
                       V.scale(V.load(force_now, i, dim), 0.5 * dt / mass[i]))
        return V.add(v_rel, V.scale(normal, V.dot(dv, normal)))
    return v_rel


@inline_any_law
def resolve(law, slot, geometry, one, two, masses, bodies, dt, features):
    """Force and moments of one contact: the sequence of this module's docstring.

    ``slot`` = (history, src, dst): the law reads history row ``src`` and writes row
    ``dst``; ``geometry`` = (normal, delta, (arm_1, arm_2)) (Eq. (1)–Eq. (3)); ``one``,
    ``two`` the bodies (see the module docstring); ``masses`` the balls' masses [kg];
    ``bodies`` = (mass, inertia, force_now, torque_now) arrays for the synchronised
    velocity, or None when the law has no dashpot (the kernel is then compiled without
    it); ``features`` = (dim, friction, rotation, rolling).

    Returns ``(force on body 2, moment on body 1, moment on body 2, e_strain, e_slip,
    e_dash)``.
    """
    dim, friction, rotation, rolling = features
    history, src, dst = slot
    normal, delta, arms = geometry
    i = one[0]
    v_rel = relative_velocity(one[1], one[2], two[-3], two[-2], normal, arms[0], arms[1])
    if bodies is None:                                       # no dashpot: nothing to book
        v_sync = v_rel
    else:
        v_sync = synced_velocity(law, v_rel, normal, arms, one, two, bodies, dt, dim,
                                 rotation)
    if len(two) == 3:                                        # a wall: body 1's mass
        m_eff = masses[i]
    else:
        m_eff = masses[i] * masses[two[0]] / (masses[i] + masses[two[0]])
    contact = Contact(normal, delta, v_rel, v_sync, one[2], two[-2], one[3], two[-1], m_eff,
                      V.sub(two[-3], one[1]))
    force, m_roll, _, e_strain, e_slip, e_dash = respond(
        law, contact, history, src, dst, dt, dim, friction, rotation, rolling)
    m_1 = V.ZERO
    m_2 = V.ZERO
    if rotation:
        n_x_f = V.cross(normal, force)
        m_1 = V.scale(n_x_f, -arms[0])                      # Eq. (10)
        m_2 = V.scale(n_x_f, -arms[1])
        if rolling:
            m_1 = V.sub(m_1, m_roll)
            m_2 = V.add(m_2, m_roll)
    return force, m_1, m_2, e_strain, e_slip, e_dash


__all__ = ["Contact", "relative_velocity", "resolve"]
