"""Critical timestep of the explicit scheme, estimated from masses and stiffnesses.

Following PFC, each ball is treated as a mass on the springs of its contacts::

    dt_tran = sqrt(m / sum(kn + ks)),    dt_rot = sqrt(I / sum(ks R^2))

Before a run the contacts are not known, so the a-priori estimate assumes every ball
carries ``coordination = 2 dim`` contacts (a dense packing) of the stiffest kind it can
have (a wall contact where the scene has walls). A single contact of a pair is stable
with leapfrog for dt < 2 sqrt(m_eff / k); this estimate keeps a margin above that for the
collective modes of a packing.
"""
import numpy as np

from .errors import InputError, checked_number


def critical_timestep(balls, model, dim, has_walls, rotation=True, coordination=None,
                      clumps=None, bonds=None):
    """A-priori critical timestep [s] of a scene (see module docstring). With
    ``clumps`` (:class:`~granular.clumps.Clumps`), the pebbles count as their clumps
    (:meth:`~granular.clumps.Clumps.critical_timestep`), the free balls as balls. With
    ``bonds``, a bonded ball has its bonds' springs (kn A + ks A, and kn I in rotation)
    beside its contacts'.

    Examples
    --------
    >>> import granular as gr
    >>> s = gr.Scene(dim=2)
    >>> _ = s.add_balls([[0.0, 0.0]], radius=0.01, density=1000.0)
    >>> dt = critical_timestep(s.balls, gr.LinearModel(kn=1e5), 2, has_walls=False)
    >>> float(round(dt / np.sqrt(s.balls.mass[0] / (4 * 1e5)), 6))
    1.0
    """
    by_clumps = np.inf
    free = slice(None)
    if clumps is not None and len(clumps):
        by_clumps = clumps.critical_timestep(model, dim, has_walls, coordination)
        free = clumps.body < 0
    r, mass, inertia = balls.radius[free], balls.mass[free], balls.inertia[free]
    if len(r) == 0:
        return by_clumps
    z = 2 * dim if coordination is None else coordination
    partner = -np.ones_like(r) if has_walls else r
    kn, ks = model.stiffness(r, partner, dim)
    bonded, bonded_rot = _bond_springs(bonds, len(balls), dim)
    with np.errstate(over="ignore"):       # out of range: 0 or inf, refused by the caller
        dt = np.sqrt(mass / (z * (kn + (ks if model.friction else 0.0)) + bonded[free])).min()
    turning = (z * ks * r**2 if model.friction else 0.0) + bonded_rot[free]
    if rotation and np.any(turning > 0):
        with np.errstate(divide="ignore"):
            dt = min(dt, np.sqrt(inertia / turning).min())
    return min(float(dt * model.timestep_factor()), by_clumps)


def _bond_springs(bonds, n, dim):
    """Per ball: the sum of its bonds' translational (kn A + ks A) and rotational
    (kn I, and ks J in 3D) stiffnesses, zero without bonds."""
    k, k_rot = np.zeros(n), np.zeros(n)
    if bonds is None or not len(bonds):
        return k, k_rot
    from .contact.bond import sections
    A, I, J = sections(bonds.props[:, 5], dim)
    J = J if dim == 3 else 0.0 * J                       # no twist in 2D
    kn, ks = bonds.props[:, 0], bonds.props[:, 1]
    for end in (0, 1):
        np.add.at(k, bonds.pairs[:, end], (kn + ks) * A)
        np.add.at(k_rot, bonds.pairs[:, end], kn * I + ks * J)
    return k, k_rot


def current_timestep(balls, model, contacts, dim, clumps=None):
    """Critical timestep [s] from the ball-ball contacts present now (a
    :class:`~granular.contact.state.ContactView`): sqrt(m / sum(kn + ks)) per body (a
    ball, or a clump with the springs of all its pebbles).

    inf when nothing touches (no balls left, or none in contact): no contact then limits
    the step, and the a-priori estimate (:func:`critical_timestep`) is the one to use."""
    if len(balls) == 0 or contacts is None or not np.any(contacts.touching):
        return np.inf
    i, j = contacts.pairs.T
    kn, ks = model.tangent_stiffness(balls.radius[i], balls.radius[j], dim,
                                     np.maximum(contacts.overlap, 0.0))
    body = np.arange(len(balls))
    mass = balls.mass
    if clumps is not None and len(clumps):               # a pebble's springs are its clump's
        body = np.where(clumps.body >= 0, len(balls) + clumps.body, body)
        mass = np.concatenate([mass, clumps.mass])
    k_sum = np.zeros(len(mass))
    k = (kn + (ks if model.friction else 0.0)) * contacts.touching
    np.add.at(k_sum, body[i], k)
    np.add.at(k_sum, body[j], k)
    with np.errstate(divide="ignore"):
        return float(np.sqrt(mass / k_sum).min())


def dashpot_factor(zeta):
    """How much a dashpot of damping ratio ``zeta`` shortens the critical timestep.

    Central differences on x'' = -w^2 x - 2 zeta w x' are stable for
    dt < (2/w)(sqrt(1 + zeta^2) - zeta); the estimate keeps its margin and takes the same
    factor (1 without dashpots, 0.76 at zeta = 0.28, i.e. restitution 0.4; 0.48 at 0.8).
    """
    return float(np.sqrt(1.0 + zeta * zeta) - zeta)


def contact_duration(model, r1, r2=None, m1=None, m2=None, *, dim):
    """Duration [s] of an undamped linear contact: pi sqrt(m_eff / kn)."""
    if m1 is None:
        raise InputError("contact_duration: give the mass m1 [kg] (and m2 for a ball pair; "
                         "none for a ball on a wall).")
    r1, m1 = (checked_number("contact_duration", name, value, low=0.0, low_inclusive=False)
              for name, value in (("r1", r1), ("m1", m1)))
    r2, m2 = (None if value is None else checked_number(
        "contact_duration", name, value, low=0.0, low_inclusive=False)
        for name, value in (("r2", r2), ("m2", m2)))
    kn = model.normal_stiffness(r1, r2, dim=dim)
    m_eff = m1 if m2 is None else m1 * m2 / (m1 + m2)
    return float(np.pi * np.sqrt(m_eff / kn))


def restitution(damping_ratio):
    """Coefficient of restitution of a linear spring-dashpot contact (dp_mode 0)."""
    z = checked_number("restitution", "damping_ratio", damping_ratio, low=0.0,
                       fix="Give a damping ratio in [0, 1).")
    if z >= 1.0:
        raise InputError(f"restitution: damping_ratio={z} must be < 1 (no rebound at or "
                         "above critical damping).")
    return float(np.exp(-z * np.pi / np.sqrt(1.0 - z * z)))


__all__ = ["critical_timestep", "current_timestep", "dashpot_factor", "contact_duration", "restitution"]
