"""Rolling resistance: PFC's rrlinear sub-model, for discs and spheres alike.

A rolling spring-slider between two bodies resists their relative rotation::

    k_r = k_s R_eff^2,   R_eff = R1 R2 / (R1 + R2) ball-ball,  R ball-facet
    M_r <- M_r - k_r (w2 - w1)_b dt          (b: the bending part, normal to n, in 3D)
    |M_r| <= M* = mu_r R_eff F_n            (F_n: the normal spring force)

Body 2 gets +M_r, body 1 gets -M_r. In 2D (w along z, n in the plane) the whole relative
spin is bending, so the same lines give PFC2D's scalar rolling moment.
"""

import math

from .. import _vec as V
from .._jit import inline
from .tangential import in_plane, slip_loss


@inline
def effective_radius(r1, r2):
    """R_eff of rrlinear: R1 R2 / (R1 + R2) ball-ball, R1 ball-facet (``r2 < 0``)."""
    if r2 < 0.0:
        return r1
    return r1 * r2 / (r1 + r2)


@inline
def rolling_law(normal, w_rel, moment, ks, r_eff, fn_spring, mu_r, dt):
    """New rolling moment on body 2, its strain energy and the energy lost to rolling slip
    (:func:`~granular.contact.tangential.slip_loss`, second order in dt).

    ``w_rel`` = w2 - w1 (3-vectors), ``moment`` the rolling moment stored last step.
    """
    kr = ks * r_eff * r_eff
    m = in_plane(moment, normal)                             # keep it in the contact plane
    bend = V.sub(w_rel, V.scale(normal, V.dot(w_rel, normal)))
    trial = V.sub(m, V.scale(bend, kr * dt))
    m_max = mu_r * r_eff * fn_spring
    trial2 = V.dot(trial, trial)
    e_slip = 0.0
    if trial2 > m_max * m_max:
        trial_mag = math.sqrt(trial2)
        e_slip = slip_loss(m, trial, trial_mag, m_max, kr)
        trial = V.scale(trial, m_max / trial_mag)
        trial2 = m_max * m_max
    e_strain = 0.5 * trial2 / kr if kr > 0.0 else 0.0
    return trial, e_strain, e_slip


