"""Hertz–Mindlin: the nonlinear elastic law of LIGGGHTS's ``model hertz tangential history``.

Written once on 3-vectors, for ball-ball and ball-facet contacts in 2D and 3D, through the
contact-law protocol of :mod:`granular.contact.law`::

    F_n = 4/3 E* sqrt(R*) delta^(3/2)  +  F_d              normal (Hertz)
    k_t = 8 G* sqrt(R* delta)                              tangential (Mindlin, no slip)
    F_t = -k_t xi,   |F_t| <= mu F_n                       Coulomb limit on the whole F_n >= 0
    1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2,   1/G* = (2 - nu1)/G1 + (2 - nu2)/G2
    R* = R1 R2 / (R1 + R2) (ball-facet: R),   m* likewise

The dashpots are Tsuji's, F_d = -2 sqrt(5/6) beta sqrt(S m*) v with S = 2 E* sqrt(R* delta)
normal and k_t tangential (off while the contact slides, and cut so that |F_t| never
passes mu F_n), on the velocity at the force's own time; the normal force never pulls (LIGGGHTS's ``limitForce on``), and beta is found
for the requested restitution by solving the impact (:mod:`granular.contact.hertz_damping`).

The history is LIGGGHTS's: the tangential *displacement* xi, integrated from the relative
velocity and turned with the contact, and the force is -k_t xi with k_t at today's overlap.
The known subtlety: F_t then follows the overlap at fixed xi (it falls as sqrt(delta) when
the pair unloads and is zero when the contact ends), so the tangential spring is not a
potential: its energy 1/2 k_t xi^2 changes by 1/2 (dk_t) xi^2 with no work done. The law
books that change in the slip channel (``friction_loss``) so the ledger still closes.

2D: PFC2D applies its Hertz model, formulated for spheres, unchanged to the contacts of its
discs (Itasca, PFC 7 manual, "Hertz Model"); so does this law. The force is in N on a disc
of unit thickness (mass rho pi R^2 x 1 m), not per metre of contact line.
"""
import dataclasses
import math
from collections import namedtuple

import numpy as np

from .. import _vec as V
from .._jit import inline
from ..errors import InputError, checked_number
from .hertz_damping import damping_ratio
from .law import ContactLaw, register_response, shear_and_rolling
from .rolling import effective_radius, rolling_law
from .tangential import in_plane, slip_loss, twist_of, twisted

#: The Hertz law's record in compiled code: effective moduli E*, G* [Pa] of ball-ball and
#: ball-facet contacts, friction, Tsuji's beta (as both dashpot ratios of the protocol),
#: rolling resistance and the overlap ratio of the timestep estimate.
HertzParams = namedtuple("HertzParams", "e_ball g_ball e_wall g_wall fric dp_nratio "
                                        "dp_sratio rr_fric dt_overlap")

#: The overlap, as a fraction of R*, at which :meth:`HertzModel.stiffness` takes the tangent
#: stiffness for the a-priori timestep: an impact of glass spheres at 20 m/s (Chung & Ooi's
#: test 1) reaches 5.5 %, a ball in a column of soft grains under 1 %.
DT_OVERLAP = 0.05
#: sqrt(5/6), the factor of Tsuji's dashpot.
_TSUJI = math.sqrt(5.0 / 6.0)


def _number(name, value, **limits):
    return checked_number("HertzModel", name, value, **limits)


@dataclasses.dataclass(frozen=True, kw_only=True)
class HertzModel(ContactLaw):
    """Hertz–Mindlin contact law (see the module docstring), in SI units.

    Parameters
    ----------
    shear_modulus : float
        The balls' shear modulus G [Pa] (Young's modulus E = 2 G (1 + nu)).
    poisson : float
        The balls' Poisson ratio nu [-], in [0, 0.5).
    fric : float
        Friction coefficient mu [-] (0: frictionless, no tangential history).
    restitution : float, optional
        Normal restitution e in (0, 1] of a two-body impact, given by Tsuji's dashpots
        (normal and tangential). None (default): no dashpots, e = 1.
    rr_fric : float
        Rolling resistance mu_r [-] of :mod:`granular.contact.rolling`, with
        k_r = k_t R_eff^2 at the current overlap (default 0: off).
    wall_shear_modulus, wall_poisson : float, optional
        The walls' elastic constants. None (default): rigid walls (E = infinity), as
        Chung & Ooi's tests on a plane assume; ``wall_poisson`` defaults to ``poisson``.
    dt_overlap : float
        The overlap / R* at which the a-priori timestep takes the stiffness
        (:data:`DT_OVERLAP`).

    Examples
    --------
    >>> m = HertzModel(shear_modulus=20e9, poisson=0.2, fric=0.35)   # glass
    >>> round(m.e_star() / 1e9, 2)           # ball-ball E* = E / (2 (1 - nu^2)) [GPa]
    25.0
    >>> round(m.normal_force(1e-4, 0.01, 0.01), 1)   # 4/3 E* sqrt(R*) delta^1.5 [N]
    2357.0
    """

    shear_modulus: float
    poisson: float
    fric: float = 0.0
    restitution: float = None
    rr_fric: float = 0.0
    wall_shear_modulus: float = None
    wall_poisson: float = None
    dt_overlap: float = DT_OVERLAP

    def __post_init__(self):
        pos = "Use a positive value [Pa]."
        checked = dict(
            shear_modulus=_number("shear_modulus", self.shear_modulus, low=0.0,
                                  low_inclusive=False, fix=pos),
            poisson=_poisson("poisson", self.poisson),
            fric=_number("fric", self.fric, low=0.0, fix="Use mu >= 0 (0: frictionless)."),
            rr_fric=_number("rr_fric", self.rr_fric, low=0.0,
                            fix="Use mu_r >= 0 (0: no rolling resistance)."),
            dt_overlap=_number("dt_overlap", self.dt_overlap, low=0.0, low_inclusive=False,
                               fix="Use a fraction of R* such as 0.05."))
        if self.restitution is not None:
            e = _number("restitution", self.restitution, low=0.0, low_inclusive=False,
                        fix="Use e in (0, 1] (None: no damping).")
            if e > 1.0:
                raise InputError(f"HertzModel: restitution={e} must be <= 1 (a rebound "
                                 "faster than the impact would create energy). Use e in "
                                 "(0, 1].")
            checked["restitution"] = e
        if self.wall_shear_modulus is None:
            if self.wall_poisson is not None:
                raise InputError("HertzModel: wall_poisson= needs wall_shear_modulus= (the "
                                 "walls are rigid without it, and a rigid wall has no "
                                 "Poisson ratio).")
        else:
            checked["wall_shear_modulus"] = _number(
                "wall_shear_modulus", self.wall_shear_modulus, low=0.0, low_inclusive=False,
                fix="Use a positive value [Pa], or None for rigid walls.")
            checked["wall_poisson"] = _poisson(
                "wall_poisson", self.poisson if self.wall_poisson is None else self.wall_poisson)
        if checked["rr_fric"] > 0.0 and checked["fric"] == 0.0:
            raise InputError("HertzModel: rr_fric > 0 needs fric > 0 (rolling resistance "
                             "uses the tangential stiffness of a frictional contact).")
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    friction = property(lambda self: self.fric > 0.0,
                        doc="True when the law carries a tangential force.")
    rolling = property(lambda self: self.rr_fric > 0.0,
                       doc="True when the law resists rolling.")

    @property
    def beta(self):
        """Tsuji's dashpot ratio beta [-] for the restitution (0 without damping)."""
        return 0.0 if self.restitution is None else damping_ratio(self.restitution)

    @property
    def youngs_modulus(self):
        """The balls' Young's modulus E = 2 G (1 + nu) [Pa]."""
        return 2.0 * self.shear_modulus * (1.0 + self.poisson)

    def e_star(self, wall=False):
        """Effective modulus E* [Pa] of a ball-ball (or ball-wall) contact."""
        nu = self.poisson
        inv = (1.0 - nu * nu) / self.youngs_modulus
        if not wall:
            return 1.0 / (2.0 * inv)
        if self.wall_shear_modulus is not None:
            nw = self.wall_poisson
            inv += (1.0 - nw * nw) / (2.0 * self.wall_shear_modulus * (1.0 + nw))
        return 1.0 / inv

    def g_star(self, wall=False):
        """Effective shear modulus G* [Pa] of a ball-ball (or ball-wall) contact."""
        inv = (2.0 - self.poisson) / self.shear_modulus
        if not wall:
            return 1.0 / (2.0 * inv)
        if self.wall_shear_modulus is not None:
            inv += (2.0 - self.wall_poisson) / self.wall_shear_modulus
        return 1.0 / inv

    def params(self):
        """The parameters as the kernels receive them (:data:`HertzParams`)."""
        beta = self.beta
        return HertzParams(e_ball=self.e_star(), g_ball=self.g_star(),
                           e_wall=self.e_star(True), g_wall=self.g_star(True),
                           fric=self.fric, dp_nratio=beta, dp_sratio=beta if self.friction
                           else 0.0, rr_fric=self.rr_fric, dt_overlap=self.dt_overlap)

    def history_columns(self, dim):
        """Tangential displacement xi (dim columns) when frictional, rolling moment (1 in
        2D, 3 in 3D) when it resists rolling."""
        return shear_and_rolling(self, dim)

    def stiffness(self, r1, r2, dim):
        """Tangent ``(k_n, k_t)`` [N/m] at the overlap :attr:`dt_overlap` R* (the a-priori
        timestep's); ``r2 < 0`` marks ball-facet."""
        return self.tangent_stiffness(r1, r2, dim, None)

    def tangent_stiffness(self, r1, r2, dim, overlap):
        """Tangent ``(k_n, k_t)`` [N/m]: dF_n/d delta = 2 E* sqrt(R* delta) and k_t, at
        overlaps ``overlap`` [m] (None: :attr:`dt_overlap` R*)."""
        r1 = np.asarray(r1, dtype=float)
        r2 = np.broadcast_to(np.asarray(r2, dtype=float), r1.shape)
        wall = r2 < 0
        r_star = np.where(wall, r1, r1 * r2 / np.where(wall, 1.0, r1 + r2))
        delta = self.dt_overlap * r_star if overlap is None else np.asarray(overlap, float)
        root = np.sqrt(r_star * np.maximum(delta, 0.0))
        kn = 2.0 * np.where(wall, self.e_star(True), self.e_star()) * root
        kt = 8.0 * np.where(wall, self.g_star(True), self.g_star()) * root
        return kn, kt

    def timestep_factor(self):
        """The dashpots' shortening of the critical timestep: the linear law's at the
        damping ratio sqrt(5/6) beta that Tsuji's dashpot has on the tangent stiffness."""
        from ..timestep import dashpot_factor
        return dashpot_factor(_TSUJI * self.beta)

    def stored_energy(self, delta, r1, r2, history, dim):
        """Strain energy [J]: 2/5 F_n delta (Hertz), 1/2 k_t xi^2, 1/2 M_r^2 / k_r."""
        delta = np.maximum(np.asarray(delta, dtype=float), 0.0)
        kn, kt = self.tangent_stiffness(r1, r2, dim, delta)
        e = 0.4 * (2.0 / 3.0) * kn * delta * delta          # F_n = 2/3 k_n delta
        cols = self.columns(dim)
        if "shear" in cols:
            e = e + 0.5 * kt * np.sum(history[:, cols["shear"]] ** 2, axis=1)
        if "rolling" in cols:
            m = history[:, cols["rolling"]]
            r_eff = np.where(np.asarray(r2) < 0, r1, r1 * r2 / (r1 + r2))
            with np.errstate(divide="ignore", invalid="ignore"):
                e = e + np.where(kt > 0, 0.5 * np.sum(m * m, axis=1)
                                 / (kt * r_eff * r_eff), 0.0)
        return float(np.sum(e))

    def normal_force(self, delta, r1, r2=None):
        """Elastic normal force 4/3 E* sqrt(R*) delta^(3/2) [N] at overlap ``delta`` [m]
        of a ball pair (or a ball on a wall, ``r2=None``)."""
        wall = r2 is None
        r_star = r1 if wall else r1 * r2 / (r1 + r2)
        return 4.0 / 3.0 * self.e_star(wall) * math.sqrt(r_star) * float(delta) ** 1.5

    def __repr__(self):
        walls = ("rigid walls" if self.wall_shear_modulus is None else
                 f"wall_shear_modulus={self.wall_shear_modulus:g}, "
                 f"wall_poisson={self.wall_poisson:g}")
        return (f"HertzModel(shear_modulus={self.shear_modulus:g}, poisson={self.poisson:g}, "
                f"fric={self.fric:g}, restitution={self.restitution}, "
                f"rr_fric={self.rr_fric:g}, {walls})")


def _poisson(name, value):
    nu = _number(name, value, low=0.0, fix="Use nu in [0, 0.5).")
    if nu >= 0.5:
        raise InputError(f"HertzModel: {name}={nu} must be < 0.5 (0.5 is incompressible, "
                         "where G* and E* are not those of an elastic solid). Use nu in "
                         "[0, 0.5).")
    return nu


@inline
def hertz_response(law, c, history, src, dst, dt, dim, friction, rotation, rolling):
    """The Hertz law's response to one contact (the protocol's
    :func:`~granular.contact.law.respond`): normal force and dashpot, the tangential
    displacement and its Coulomb limit and dashpot, then rolling resistance. History:
    the tangential displacement xi in columns ``0:dim``, the rolling moment after it."""
    wall = c.r_2 < 0.0
    r_star = c.r_1 if wall else c.r_1 * c.r_2 / (c.r_1 + c.r_2)
    e_star = law.e_wall if wall else law.e_ball
    g_star = law.g_wall if wall else law.g_ball
    normal, delta, v_rel, m_eff = c.normal, c.delta, c.v_rel, c.m_eff
    root = math.sqrt(r_star * delta)
    fn_spring = 4.0 / 3.0 * e_star * root * delta
    v_n = V.dot(v_rel, normal)
    fn_dash = 0.0
    if law.dp_nratio > 0.0:       # at the force's own time (v_sync), not half a step back
        fn_dash = -2.0 * _TSUJI * law.dp_nratio * math.sqrt(2.0 * e_star * root * m_eff) \
            * V.dot(c.v_sync, normal)
    fn = fn_spring + fn_dash
    if fn < 0.0:                                    # never pulls (limitForce on)
        fn_dash = -fn_spring
        fn = 0.0
    force = V.scale(normal, fn)
    e_dash = -fn_dash * V.dot(c.v_sync, normal) * dt
    e_strain = 0.4 * fn_spring * delta
    e_slip = 0.0
    kt = 8.0 * g_star * root
    kt_old = kt
    turn = twist_of(normal, c.w_1, c.w_2, dt) if rotation and dim == 3 else (0.0, 0.0)
    if friction:
        xi = V.load(history, src, dim)
        if rotation and dim == 3:
            xi = twisted(xi, normal, turn)
        xi = in_plane(xi, normal)
        xi_old = xi
        kt_old = 8.0 * g_star * math.sqrt(r_star * max(_overlap_before(c, dt), 0.0))
        v_t = V.sub(v_rel, V.scale(normal, v_n))
        xi = V.add(xi, V.scale(v_t, dt))
        f_max = law.fric * fn
        trial2 = kt * kt * V.dot(xi, xi)
        if trial2 > f_max * f_max:                          # the spring slides
            trial = math.sqrt(trial2)
            e_slip += slip_loss(V.scale(xi_old, kt_old), V.scale(xi, kt), trial, f_max, kt)
            xi = V.scale(xi, f_max / trial)
        # the spring's energy change as k_t follows the overlap, at fixed xi: taken over
        # the step at the mean of xi's two ends (second order in dt)
        e_slip -= 0.5 * (kt - kt_old) * V.dot(xi_old, xi)
        spring = V.scale(xi, -kt)
        force = V.add(force, spring)
        if law.dp_sratio > 0.0 and trial2 < f_max * f_max:
            ct = 2.0 * _TSUJI * law.dp_sratio * math.sqrt(kt * m_eff)
            v_t_sync = V.sub(c.v_sync, V.scale(normal, V.dot(c.v_sync, normal)))
            damp = V.scale(v_t_sync, -ct)
            share = _within_coulomb(spring, damp, f_max)
            force = V.add(force, V.scale(damp, share))
            e_dash += share * ct * V.dot(v_t_sync, v_t_sync) * dt
        V.store(history, dst, xi, dim)
        e_strain += 0.5 * kt * V.dot(xi, xi)
    m_roll = V.ZERO
    if rolling:
        m_old = V.load_angular_at(history, src, dim, dim)
        if dim == 3:
            m_old = twisted(m_old, normal, turn)
        r_eff = effective_radius(c.r_1, c.r_2)
        if kt_old > 0.0 and kt > 0.0:       # the rolling spring's stiffness change, likewise
            e_slip -= 0.5 * V.dot(m_old, m_old) * (1.0 / kt - 1.0 / kt_old) / (r_eff * r_eff)
        m_roll, e_roll, slip_roll = rolling_law(normal, V.sub(c.w_2, c.w_1), m_old, kt,
                                                r_eff, fn_spring, law.rr_fric, dt)
        V.store_angular_at(history, dst, dim, m_roll, dim)
        e_strain += e_roll
        e_slip += slip_roll
    return force, m_roll, fn_spring, e_strain, e_slip, e_dash


@inline
def _overlap_before(c, dt):
    """The contact's overlap one step ago [m], when the centres were v dt back along the
    drift: exact for a ball pair, and for a facet on its face (a plane that translates)."""
    if c.r_2 < 0.0:
        return c.delta + V.dot(c.v_centres, c.normal) * dt
    reach = c.r_1 + c.r_2
    return reach - V.norm(V.sub(V.scale(c.normal, reach - c.delta), V.scale(c.v_centres, dt)))


@inline
def _within_coulomb(spring, damp, f_max):
    """The share s in [0, 1] of the tangential dashpot force that keeps
    |spring + s damp| <= f_max (|spring| <= f_max): LIGGGHTS adds the whole dashpot even
    beyond the Coulomb limit, 5.6 mu F_n in the first step of Chung & Ooi's test 6."""
    b2 = V.dot(damp, damp)
    total = V.add(spring, damp)
    if V.dot(total, total) <= f_max * f_max or b2 == 0.0:
        return 1.0
    ab = V.dot(spring, damp)
    room = f_max * f_max - V.dot(spring, spring)
    return (-ab + math.sqrt(max(ab * ab + b2 * room, 0.0))) / b2


register_response(HertzParams, hertz_response)

__all__ = ["HertzModel", "HertzParams", "DT_OVERLAP"]
