"""The shear spring's stored force follows the contact as it turns (PFC's two rotations).

Between steps a contact's normal turns and the pair spins about it. The stored shear
force (and a rolling moment) is carried along: turned into the current contact plane
keeping its magnitude (:func:`in_plane`), and in 3D turned about the normal by the
pair's mean spin about it (:func:`twist_of`, :func:`twisted`). Laws call these before the
increment of Eq. (7)–Eq. (8), and book a slider's loss with :func:`slip_loss`.
"""
import math

from .. import _vec as V
from .._jit import inline

#: Below this angle [rad] :func:`_sin_versin` uses its series, whose first omitted terms
#: (phi^9/9! and phi^10/10!) are under 1e-17 relative there: equal to libm's sin and cos.
SERIES_ANGLE = 0.03


@inline
def in_plane(a, normal):
    """``a`` turned into the plane normal to ``normal``, keeping its magnitude (the stored
    shear force or rolling moment follows the contact plane as it rotates)."""
    old2 = V.dot(a, a)
    b = V.sub(a, V.scale(normal, V.dot(a, normal)))
    b2 = V.dot(b, b)
    if b2 > 0.0 and b2 != old2:
        return V.scale(b, math.sqrt(old2 / b2))
    return b


@inline
def twist_of(normal, w_1, w_2, dt):
    """The turn of a contact about its normal in one step, by the pair's mean spin about
    it, ((w_1 + w_2) / 2 . n) dt: as (sin, 1 - cos) of the angle, for :func:`twisted`
    (computed once per contact, it turns both the shear force and a rolling moment)."""
    return _sin_versin(0.5 * V.dot(V.add(w_1, w_2), normal) * dt)


@inline
def twisted(a, normal, turn):
    """``a`` (the stored shear force, or a rolling moment) turned about the contact normal
    by ``turn`` = :func:`twist_of`: PFC's second rotation of the shear force, so that a
    pair spinning rigidly about its line of centres carries its shear force along."""
    s, one_minus_c = turn
    return V.add(V.sub(a, V.scale(a, one_minus_c)),
                 V.add(V.scale(V.cross(normal, a), s),
                       V.scale(normal, V.dot(normal, a) * one_minus_c)))


@inline
def slip_loss(old, trial, trial_mag, limit, k):
    """Energy [J] lost in one step by a spring-slider of stiffness ``k`` whose trial force
    ``trial`` (magnitude ``trial_mag`` > ``limit``) is cut back to the limit: the force
    over the slip (trial_mag - limit) / k, by the trapezoidal rule, the mean of its
    components along the slip at the step's two ends: ``old`` (the stored force at the
    start, turned into today's plane) and the limit at the end. With the spring's energy
    change this is exactly the work that the force did on the bodies over the step, so
    the books close to second order in dt; the limit alone (the end of the step) would
    miss the change of mu F_n over the step, an error of first order."""
    return 0.5 * (limit + V.dot(old, trial) / trial_mag) * (trial_mag - limit) / k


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
