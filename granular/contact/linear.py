"""PFC's linear contact model: Eq. (4)–Eq. (9) of the source study.

The law is written once, on 3-vectors (see :mod:`granular._vec`), and serves ball-ball and
ball-facet contacts, in 2D and in 3D, through the contact-law protocol of
:mod:`granular.contact.law`. Its sub-models run in one fixed order: normal spring
(Eq. (5)), normal dashpot, shear spring (Eq. (6)–Eq. (8)) with the stored shear force turned
into the current contact plane, Coulomb limit (Eq. (9)), shear dashpot; then rolling
resistance (:mod:`granular.contact.rolling`).
"""
import dataclasses
import math
from collections import namedtuple

import numpy as np

from .. import _vec as V
from .._jit import inline, njit
from ..errors import InputError, checked_number
from ..timestep import dashpot_factor
from .law import ContactLaw, register_response, shear_and_rolling
from .rolling import effective_radius, rolling_law
from .tangential import in_plane, slip_loss, twist_of, twisted

#: The linear law's record in compiled code (all floats; ``deformable`` 1 for the
#: deformability rule, 0 for direct stiffnesses).
LinearParams = namedtuple("LinearParams", "emod kratio kn ks fric dp_nratio dp_sratio "
                                          "dp_mode deformable rr_fric")


def _check_number(name, value, **limits):
    return checked_number("LinearModel", name, value, **limits)


@dataclasses.dataclass(frozen=True, kw_only=True)
class LinearModel(ContactLaw):
    """PFC's linear contact model with optional viscous dashpots (Eq. (4)–Eq. (9)).

    Stiffnesses follow PFC's deformability rule unless given directly::

        kn = A * emod / L,    ks = kn / kratio
        A = 2 r t (2D, t = 1 m)  or  pi r^2 (3D)
        ball-ball:  r = min(R1, R2),  L = R1 + R2
        ball-facet: r = R,            L = R

    Validated on construction and immutable: ``model.replace(fric=0.5)`` gives a new,
    checked model.

    Parameters
    ----------
    emod : float, optional
        Effective modulus E* [Pa] (Table 1: 1e6). Give either ``emod`` or ``kn``.
    kratio : float
        Normal-to-shear stiffness ratio kn/ks [-] (Table 1: 1.0).
    fric : float
        Friction coefficient mu [-] of the Coulomb limit, Eq. (9) (Table 1: 0.35).
        ``fric=0`` makes the scene frictionless: no shear force and no shear history.
    dp_nratio, dp_sratio : float
        Normal and shear dashpot as critical-damping ratios zeta in [0, 1):
        ``c = 2 zeta sqrt(m_eff k)``. For a two-body impact with ``dp_mode=0`` the
        restitution is ``e = exp(-zeta pi / sqrt(1 - zeta^2))``.
    dp_mode : {0, 1, 2, 3}
        PFC's dashpot modes. 0: full normal and shear dashpots (the normal dashpot may
        pull near separation); 1: no-tension normal force (spring + dashpot >= 0);
        2: shear dashpot off while the contact slides; 3: both 1 and 2.
    kn, ks : float, optional
        Direct normal and shear stiffness [N/m] instead of the deformability rule.
        ``ks`` defaults to ``kn / kratio``.
    rr_fric : float
        Rolling resistance coefficient mu_r [-] of PFC's rrlinear sub-model (default 0:
        off). See :mod:`granular.contact.rolling`.

    Examples
    --------
    >>> m = LinearModel(emod=1e6, kratio=1.0, fric=0.35)
    >>> round(m.normal_stiffness(0.004, 0.004, dim=3), 3)   # pi R E / 2
    6283.185
    >>> m.normal_stiffness(0.004, 0.004, dim=2)             # 2D: E * t
    1000000.0
    >>> m.replace(fric=0.5).fric
    0.5
    """

    emod: float = None
    kratio: float = 1.0
    fric: float = 0.0
    dp_nratio: float = 0.0
    dp_sratio: float = 0.0
    dp_mode: int = 0
    kn: float = None
    ks: float = None
    rr_fric: float = 0.0

    def __post_init__(self):
        emod, kn, ks = self.emod, self.kn, self.ks
        if (emod is None) == (kn is None):
            raise InputError("LinearModel: give exactly one of emod= (deformability rule, "
                             "Pa) or kn= (direct normal stiffness, N/m).")
        if emod is not None and ks is not None:
            raise InputError("LinearModel: ks= is only used with kn= (direct stiffnesses); with "
                             "emod= the shear stiffness is kn / kratio. Give kratio= instead, "
                             "or kn= and ks=.")
        fix_pos = "Use a positive value."
        checked = dict(
            emod=None if emod is None else _check_number("emod", emod, low=0.0,
                                                         low_inclusive=False, fix=fix_pos),
            kn=None if kn is None else _check_number("kn", kn, low=0.0, low_inclusive=False,
                                                     fix=fix_pos),
            kratio=_check_number("kratio", self.kratio, low=0.0, low_inclusive=False,
                                 fix=fix_pos),
            ks=None if ks is None else _check_number("ks", ks, low=0.0, fix=fix_pos),
            fric=_check_number("fric", self.fric, low=0.0,
                               fix="Use mu >= 0 (0: frictionless)."),
            rr_fric=_check_number("rr_fric", self.rr_fric, low=0.0,
                                  fix="Use mu_r >= 0 (0: no rolling resistance)."))
        for name in ("dp_nratio", "dp_sratio"):
            v = _check_number(name, getattr(self, name), low=0.0,
                              fix="Use a damping ratio in [0, 1).")
            if v >= 1.0:
                raise InputError(f"LinearModel: {name}={v} must be < 1 (1 is critical "
                                 "damping, where no rebound exists). Use a value in [0, 1).")
            checked[name] = v
        if self.dp_mode not in (0, 1, 2, 3) or isinstance(self.dp_mode, bool):
            raise InputError(f"LinearModel: dp_mode={self.dp_mode!r} must be 0, 1, 2 or 3 "
                             "(PFC's dashpot modes).")
        checked["dp_mode"] = int(self.dp_mode)
        if checked["ks"] == 0.0 and checked["fric"] > 0.0:
            raise InputError(f"LinearModel: ks=0 with fric={checked['fric']} > 0: a shear "
                             "spring of no stiffness carries no shear force, and its energy "
                             "Fs^2 / (2 ks) is undefined. Give ks > 0 [N/m], or fric=0 for a "
                             "frictionless model.")
        if checked["rr_fric"] > 0.0 and checked["fric"] == 0.0:
            raise InputError("LinearModel: rr_fric > 0 needs fric > 0 (rolling resistance "
                             "uses the shear stiffness of a frictional contact).")
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    @property
    def friction(self):
        """True when the model carries a shear force (and so needs shear history)."""
        return self.fric > 0.0

    @property
    def rolling(self):
        """True when the model resists rolling (and so keeps a rolling moment history)."""
        return self.rr_fric > 0.0

    @property
    def damped(self):
        return self.dp_nratio > 0.0 or self.dp_sratio > 0.0

    def params(self):
        """The parameters as the kernels receive them (:data:`LinearParams`)."""
        return LinearParams(
            emod=self.emod or 0.0, kratio=self.kratio, kn=self.kn or 0.0,
            ks=self.ks if self.ks is not None else (self.kn or 0.0) / self.kratio,
            fric=self.fric, dp_nratio=self.dp_nratio, dp_sratio=self.dp_sratio,
            dp_mode=float(self.dp_mode), deformable=1.0 if self.emod is not None else 0.0,
            rr_fric=self.rr_fric)

    def history_columns(self, dim):
        """Shear force (dim columns) when frictional, rolling moment (1 in 2D, 3 in 3D)
        when it resists rolling."""
        return shear_and_rolling(self, dim)

    def stiffness(self, r1, r2, dim):
        """``(kn, ks)`` [N/m] arrays for arrays of radii; ``r2 < 0`` marks ball-facet."""
        r1 = np.asarray(r1, dtype=float)
        r2 = np.broadcast_to(np.asarray(r2, dtype=float), r1.shape)
        return stiffness_of(np.ascontiguousarray(r1), np.ascontiguousarray(r2),
                            self.params(), dim)

    def timestep_factor(self):
        """The dashpots' shortening of the critical timestep (see
        :func:`granular.timestep.dashpot_factor`)."""
        return dashpot_factor(max(self.dp_nratio, self.dp_sratio))

    def stored_energy(self, delta, r1, r2, history, dim):
        """Strain energy [J] of contacts: normal spring, shear spring, rolling spring."""
        kn, ks = self.stiffness(r1, r2, dim)
        e = 0.5 * kn * delta**2
        cols = self.columns(dim)
        if "shear" in cols:
            s = history[:, cols["shear"]]
            e = e + 0.5 * np.sum(s * s, axis=1) / ks
        if "rolling" in cols:
            m = history[:, cols["rolling"]]
            r_eff = np.where(np.asarray(r2) < 0, r1, r1 * r2 / (r1 + r2))
            e = e + 0.5 * np.sum(m * m, axis=1) / (ks * r_eff * r_eff)
        return float(np.sum(e))

    def normal_stiffness(self, r1, r2=None, *, dim):
        """kn [N/m] of a ball-ball contact (radii r1, r2 [m]) or ball-facet (r2=None)."""
        return stiffness(float(r1), -1.0 if r2 is None else float(r2), self.params(), dim)[0]

    def shear_stiffness(self, r1, r2=None, *, dim):
        """ks [N/m] of a ball-ball contact or ball-facet contact (r2=None)."""
        return stiffness(float(r1), -1.0 if r2 is None else float(r2), self.params(), dim)[1]

    def __repr__(self):
        stiff = f"emod={self.emod:g}" if self.emod is not None else f"kn={self.kn:g}"
        return (f"LinearModel({stiff}, kratio={self.kratio:g}, fric={self.fric:g}, "
                f"dp_nratio={self.dp_nratio:g}, dp_sratio={self.dp_sratio:g}, "
                f"dp_mode={self.dp_mode}, rr_fric={self.rr_fric:g})")


@inline
def stiffness(r1, r2, law, dim):
    """(kn, ks) [N/m] of a contact; ``r2 < 0`` marks a ball-facet contact.

    Deformability rule (PFC): kn = A E* / L with A = 2 r (2D) or pi r^2 (3D).
    """
    if law.deformable == 0.0:
        return law.kn, law.ks
    if r2 < 0.0:
        r_bar = r1
        length = r1
    else:
        r_bar = min(r1, r2)
        length = r1 + r2
    kn = V.area_of(r_bar, dim) * law.emod / length
    return kn, kn / law.kratio


@inline
def linear_law(c, shear, kn, ks, law, dt, friction):
    """Force on body 2 of a contact, and the contact's new shear spring force.

    Implements Eq. (4)–Eq. (9) on the contact ``c`` (a ``Contact`` of
    :mod:`granular.contact.sequence`):
    ``c.normal`` points from body 1 to body 2, ``c.delta > 0`` is the overlap (Eq. (2)),
    ``c.v_rel`` the velocity of body 2 relative to body 1 at the contact point (at the
    half step, as in PFC's leapfrog), ``c.m_eff`` the effective mass; ``shear`` is the
    shear spring force stored at the previous step (a 3-vector). ``c.v_sync`` is ``v_rel``
    estimated at the force's own time; it only books the dashpot's dissipation (power
    F_d . v), which stays second-order accurate that way.

    Returns ``(force, shear_new, fn_spring, e_slip, e_dashpot)``: the contact force on
    body 2 [N] (body 1 gets minus it, Eq. (10)), the updated shear spring force, the normal
    spring force, the energy lost to slip and to the dashpots in this step [J].
    """
    normal, delta, v_rel, v_sync, m_eff = c.normal, c.delta, c.v_rel, c.v_sync, c.m_eff
    fn_spring = kn * delta                                  # Eq. (5), never tensile
    v_n = V.dot(v_rel, normal)
    fn_dash = 0.0
    if law.dp_nratio > 0.0:
        fn_dash = -2.0 * law.dp_nratio * math.sqrt(m_eff * kn) * v_n
        mode = law.dp_mode
        if (mode == 1.0 or mode == 3.0) and fn_spring + fn_dash < 0.0:
            fn_dash = -fn_spring                           # no-tension normal force
    force = V.scale(normal, fn_spring + fn_dash)            # Eq. (4), normal part
    e_dash = -fn_dash * V.dot(v_sync, normal) * dt
    e_slip = 0.0
    shear_new = V.ZERO
    if friction:
        v_t = V.sub(v_rel, V.scale(normal, v_n))            # Eq. (6): tangential velocity
        # Turn the stored force into the current contact plane, keeping its magnitude.
        s = in_plane(shear, normal)
        trial = V.sub(s, V.scale(v_t, ks * dt))             # Eq. (7)–Eq. (8): dF = -ks V dt
        f_max = law.fric * fn_spring                       # Eq. (9): Coulomb limit
        trial2 = V.dot(trial, trial)
        sliding = trial2 > f_max * f_max
        if sliding:
            trial_mag = math.sqrt(trial2)
            shear_new = V.scale(trial, f_max / trial_mag)
            e_slip = slip_loss(s, trial, trial_mag, f_max, ks)
        else:
            shear_new = trial
        force = V.add(force, shear_new)
        if law.dp_sratio > 0.0:
            mode = law.dp_mode
            if not (sliding and (mode == 2.0 or mode == 3.0)):
                cs = 2.0 * law.dp_sratio * math.sqrt(m_eff * ks)
                force = V.sub(force, V.scale(v_t, cs))
                v_t_sync = V.sub(v_sync, V.scale(normal, V.dot(v_sync, normal)))
                e_dash += cs * V.dot(v_t, v_t_sync) * dt
    return force, shear_new, fn_spring, e_slip, e_dash


@njit
def stiffness_of(r1, r2, law, dim):
    """(kn, ks) arrays for arrays of radii; ``r2 < 0`` marks ball-facet contacts."""
    kn = np.empty(r1.shape[0])
    ks = np.empty(r1.shape[0])
    for c in range(r1.shape[0]):
        kn[c], ks[c] = stiffness(r1[c], r2[c], law, dim)
    return kn, ks


@inline
def linear_response(law, c, history, src, dst, dt, dim, friction, rotation, rolling):
    """The linear law's response to one contact (the protocol's
    :func:`~granular.contact.law.respond`): normal, damping and tangential sub-models
    (:func:`linear_law`), then rolling resistance. History: the shear force in columns
    ``0:dim``, the rolling moment after it."""
    kn, ks = stiffness(c.r_1, c.r_2, law, dim)
    old = V.load(history, src, dim) if friction else V.ZERO
    turn = twist_of(c.normal, c.w_1, c.w_2, dt) if rotation and dim == 3 else (0.0, 0.0)
    if friction and rotation and dim == 3:
        old = twisted(old, c.normal, turn)
    force, new, fn, e_slip, e_dash = linear_law(c, old, kn, ks, law, dt, friction)
    e_strain = 0.5 * fn * c.delta                            # fn = kn delta
    if friction:
        V.store(history, dst, new, dim)
        e_strain += 0.5 * V.dot(new, new) / ks
    m_roll = V.ZERO
    if rolling:
        m_old = V.load_angular_at(history, src, dim, dim)
        if dim == 3:                      # carried with the pair's spin, like the shear
            m_old = twisted(m_old, c.normal, turn)
        m_roll, e_roll, slip_roll = rolling_law(
            c.normal, V.sub(c.w_2, c.w_1), m_old, ks, effective_radius(c.r_1, c.r_2), fn,
            law.rr_fric, dt)
        V.store_angular_at(history, dst, dim, m_roll, dim)
        e_strain += e_roll
        e_slip += slip_roll
    return force, m_roll, fn, e_strain, e_slip, e_dash


register_response(LinearParams, linear_response)
