"""The parallel bond: the glue of a cluster (PFC's linear parallel bond, in its spirit).

A bond joins two balls of a cluster through a cement of radius R_b = lambda min(R_i, R_j)
(``radius_factor`` lambda) at the contact point of Eq. (3), in parallel with the ordinary
contact law (which acts whenever the balls overlap). It carries a normal force, a shear
force and a bending moment, and in 3D a twisting moment, through stiffnesses per unit
area (kn, ks [Pa/m]), updated incrementally from the relative motion as PFC does::

    F_n += kn A dU_n               dU_n = -(v_rel . n) dt          (compression > 0)
    F_s -= ks A dU_s               dU_s = v_rel dt - (v_rel . n) n dt
    M_b -= kn I dtheta_b           dtheta = (w_2 - w_1) dt, its part normal to n
    M_t -= ks J dtheta_t           its part along n (3D only)

with the cement's area A, moment of inertia I and polar moment J: A = pi R_b^2,
I = pi R_b^4 / 4, J = pi R_b^4 / 2 in 3D; A = 2 R_b, I = 2 R_b^3 / 3 per metre of
thickness in 2D (PFC2D's unit-thickness bond). The stored shear force and bending moment
follow the contact plane as it turns (:mod:`granular.contact.tangential`).

The largest stresses at the cement's rim, tension positive::

    sigma = -F_n / A + |M_b| R_b / I,     tau = |F_s| / A + |M_t| R_b / J  (3D)

break the bond for good when sigma >= ``tensile`` (a tensile failure) or else when
tau >= ``cohesion`` + (F_n / A) tan(``friction_angle``) (a shear failure); the pair then has
only the ordinary contact law. The energy stored in the bond's springs,
F_n^2 / 2 kn A + |F_s|^2 / 2 ks A + |M_b|^2 / 2 kn I + M_t^2 / 2 ks J, is booked as strain
while the bond holds and as ``bond_loss`` when it breaks.
"""
import math

import numpy as np

from .. import _vec as V
from .._jit import inline, kernel_factory, njit, pjit, prange
from ..errors import InputError
from .sequence import relative_velocity
from .tangential import in_plane, twist_of, twisted

#: Failure modes in :attr:`Bonds.mode`.
INTACT, TENSILE, SHEAR = 0, 1, 2


class ParallelBond:
    """Properties of a parallel bond (PFC's names and units).

    Parameters
    ----------
    kn, ks : float [Pa/m]
        Normal and shear stiffness per unit area of the cement.
    tensile : float [Pa]
        Tensile strength.
    cohesion : float [Pa]
        Shear strength at zero normal stress.
    friction_angle : float [deg]
        Its increase with compression: tau_c = cohesion + sigma_n tan(friction_angle).
    radius_factor : float
        lambda: the cement's radius over the smaller ball's radius (0, 1].
    """

    def __init__(self, kn, ks, tensile, cohesion, friction_angle=0.0, radius_factor=1.0):
        for name, value in (("kn", kn), ("ks", ks), ("tensile", tensile),
                            ("cohesion", cohesion)):
            _positive(name, value)
        if not (0.0 <= float(friction_angle) < 90.0):
            raise InputError(f"ParallelBond: friction_angle={friction_angle!r} must be in "
                             "[0, 90) degrees.")
        if not (0.0 < float(radius_factor) <= 1.0):
            raise InputError(f"ParallelBond: radius_factor={radius_factor!r} must be in (0, 1].")
        self.kn, self.ks = float(kn), float(ks)
        self.tensile, self.cohesion = float(tensile), float(cohesion)
        self.friction_angle = float(friction_angle)
        self.radius_factor = float(radius_factor)

    def row(self):
        """The per-bond property row the kernel reads."""
        return [self.kn, self.ks, self.tensile, self.cohesion,
                math.tan(math.radians(self.friction_angle)), self.radius_factor]

    def __repr__(self):
        return (f"ParallelBond(kn={self.kn:g}, ks={self.ks:g}, tensile={self.tensile:g}, "
                f"cohesion={self.cohesion:g}, friction_angle={self.friction_angle:g}, "
                f"radius_factor={self.radius_factor:g})")


def _positive(name, value):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"ParallelBond: {name} must be a number; got {value!r}.") from None
    if not (math.isfinite(v) and v > 0):
        raise InputError(f"ParallelBond: {name}={value!r} must be finite and > 0 "
                         f"({'Pa/m' if name in ('kn', 'ks') else 'Pa'}).")


@inline
def section(radius, dim):
    """(A, I, J) of the cement of radius ``radius`` (2D: per metre of thickness)."""
    if dim == 2:
        return 2.0 * radius, 2.0 / 3.0 * radius ** 3, 1.0
    r4 = radius ** 4
    return math.pi * radius * radius, 0.25 * math.pi * r4, 0.5 * math.pi * r4


@inline
def bond_energy(fn, fs, mb, mt, kn, ks, section_of, dim):
    """Energy stored in a bond's four springs [J]."""
    A, I, J = section_of
    e = 0.5 * (fn * fn / (kn * A) + V.dot(fs, fs) / (ks * A) + V.dot(mb, mb) / (kn * I))
    if dim == 3:
        e += 0.5 * mt * mt / (ks * J)
    return e


@kernel_factory
def bond_kernels(dim, rotation):
    """Compiled ``(update, add_to_balls)`` for one dimension (see the module docstring)."""

    @pjit
    def update(bonds, out, balls, dt, time):
        """Every intact bond's forces advanced by one step and its strength checked.
        Returns (strain energy of the intact bonds [J], energy released by the bonds that
        broke now [J], how many broke now)."""
        pair_i, pair_j, mode, fn_a, fs_a, mb_a, mt_a, props, broke_at = bonds
        force_j, moment_i, moment_j, normal = out
        pos, vel, omega, radius = balls
        strain = 0.0
        released = 0.0
        broken = 0
        for b in prange(pair_i.shape[0]):
            if mode[b] != INTACT:
                continue
            i, j = pair_i[b], pair_j[b]
            d = V.sub(V.load(pos, j, dim), V.load(pos, i, dim))
            dist = V.norm(d)
            n = V.scale(d, 1.0 / dist)
            arm_i = radius[i] - 0.5 * (radius[i] + radius[j] - dist)     # Eq. (3)
            arm_j = dist - arm_i
            v_i, v_j = V.load(vel, i, dim), V.load(vel, j, dim)
            w_i = V.load_angular(omega, i, dim) if rotation else V.ZERO
            w_j = V.load_angular(omega, j, dim) if rotation else V.ZERO
            kn, ks, tensile, cohesion, tan_phi = (props[b, 0], props[b, 1], props[b, 2],
                                                  props[b, 3], props[b, 4])
            r_b = props[b, 5]
            A, I, J = section(r_b, dim)
            turn = twist_of(n, w_i, w_j, dt)
            fs = twisted(in_plane(V.load(fs_a, b, dim), n), n, turn)
            mb = twisted(in_plane((mb_a[b, 0], mb_a[b, 1], mb_a[b, 2]), n), n, turn)
            v_rel = relative_velocity(v_i, w_i, v_j, w_j, n, arm_i, arm_j)
            v_n = V.dot(v_rel, n)
            fn = fn_a[b] - kn * A * v_n * dt
            fs = V.sub(fs, V.scale(V.sub(v_rel, V.scale(n, v_n)), ks * A * dt))
            turn_rel = V.scale(V.sub(w_j, w_i), dt)
            theta_t = V.dot(turn_rel, n)
            mb = V.sub(mb, V.scale(V.sub(turn_rel, V.scale(n, theta_t)), kn * I))
            mt = mt_a[b] - ks * J * theta_t if dim == 3 else 0.0
            sigma = -fn / A + V.norm(mb) * r_b / I
            tau = V.norm(fs) / A + (abs(mt) * r_b / J if dim == 3 else 0.0)
            energy = bond_energy(fn, fs, mb, mt, kn, ks, (A, I, J), dim)
            failed = INTACT
            if sigma >= tensile:
                failed = TENSILE
            elif tau >= cohesion + fn / A * tan_phi:
                failed = SHEAR
            if failed != INTACT:
                mode[b] = failed
                broke_at[b] = time
                released += energy
                broken += 1
                fn, fs, mb, mt = 0.0, V.ZERO, V.ZERO, 0.0
            else:
                strain += energy
            fn_a[b] = fn
            V.store(fs_a, b, fs, dim)
            for k in range(3):
                mb_a[b, k] = mb[k]
            mt_a[b] = mt
            f = V.add(V.scale(n, fn), fs)                             # on ball j
            m = V.add(mb, V.scale(n, mt))
            V.store(force_j, b, f, dim)
            for k in range(3):
                normal[b, k] = n[k]
            m_i = V.sub(V.scale(V.cross(n, f), -arm_i), m)              # Eq. (10)
            m_j = V.add(V.scale(V.cross(n, f), -arm_j), m)
            for k in range(3):
                moment_i[b, k] = m_i[k]
                moment_j[b, k] = m_j[k]
        return strain, released, broken

    @njit
    def add_to_balls(bonds, out, force, torque):
        """The bonds' forces and moments added to the balls' sums (serial: no races)."""
        pair_i, pair_j, mode = bonds[0], bonds[1], bonds[2]
        force_j, moment_i, moment_j, _ = out
        for b in range(pair_i.shape[0]):
            if mode[b] != INTACT:
                continue
            i, j = pair_i[b], pair_j[b]
            f = V.load(force_j, b, dim)
            V.store(force, i, V.sub(V.load(force, i, dim), f), dim)
            V.store(force, j, V.add(V.load(force, j, dim), f), dim)
            if rotation:
                m_i = (moment_i[b, 0], moment_i[b, 1], moment_i[b, 2])
                m_j = (moment_j[b, 0], moment_j[b, 1], moment_j[b, 2])
                V.store_angular(torque, i, V.add(V.load_angular(torque, i, dim), m_i), dim)
                V.store_angular(torque, j, V.add(V.load_angular(torque, j, dim), m_j), dim)

    return update, add_to_balls


class Bonds:
    """The bonds of a running simulation (``sim.bonds``).

    Attributes
    ----------
    pairs : (n, 2) int
        The bonded balls (indices of ``sim.balls``).
    mode : (n,) uint8
        0 intact, 1 broken in tension, 2 broken in shear (:data:`TENSILE`, :data:`SHEAR`).
    broke_at : (n,) [s]
        When each bond broke (NaN while intact); ``broke_where`` (n, dim) [m]: the contact
        point then.
    normal_force : (n,) [N]
        The bond's normal force now (compression > 0).
    force : (n, dim) [N], moment : (n,) in 2D, (n, 3) in 3D [N m]
        The bond's force on the second ball and its bending plus twisting moment now.
    """

    def __init__(self, pairs, props, dim, rotation):
        self.dim = dim
        n = len(pairs)
        self.pairs = np.asarray(pairs, dtype=np.int64).reshape(n, 2)
        self.props = np.asarray(props, dtype=float).reshape(n, 6)
        self.mode = np.zeros(n, dtype=np.uint8)
        self.normal_force = np.zeros(n)
        self.shear_force = np.zeros((n, dim))
        self.bending = np.zeros((n, 3))
        self.twist = np.zeros(n)
        self.broke_at = np.full(n, np.nan)
        self.broke_where = np.full((n, dim), np.nan)
        self._out = (np.zeros((n, dim)), np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3)))
        self._update, self._add = bond_kernels(dim, rotation)

    @classmethod
    def of_scene(cls, scene):
        """The bonds of a scene's clusters (none: an empty set)."""
        pairs = [p for p, _ in scene.bonds]
        rows = [r for _, r in scene.bonds]
        return cls(np.concatenate(pairs) if pairs else np.zeros((0, 2)),
                   np.concatenate(rows) if rows else np.zeros((0, 6)), scene.dim,
                   scene.rotation)

    def __len__(self):
        return len(self.pairs)

    def _arrays(self):
        return (self.pairs[:, 0].copy(), self.pairs[:, 1].copy(), self.mode,
                self.normal_force, self.shear_force, self.bending, self.twist, self.props,
                self.broke_at)

    def update(self, balls, dt, time, ledger):
        """The bond stage of the force-displacement law (after the contacts)."""
        if not len(self):
            return
        before = self.mode.copy()
        strain, released, broken = self._update(
            self._packed(), self._out, (balls.pos, balls.vel, balls.angular, balls.radius),
            dt, time)
        if broken:
            now = np.flatnonzero(before != self.mode)
            i, j = self.pairs[now].T
            n = balls.pos[j] - balls.pos[i]
            dist = np.linalg.norm(n, axis=1)[:, None]
            arm = balls.radius[i][:, None] - 0.5 * (balls.radius[i] + balls.radius[j])[:, None] \
                + 0.5 * dist
            self.broke_where[now] = balls.pos[i] + n / dist * arm
        ledger.book_bonds(strain, released)

    def _packed(self):
        packed = self.__dict__.get("_pack")
        if packed is None:
            packed = self._pack = self._arrays()
        return packed

    def add_to_balls(self, balls):
        if len(self):
            self._add(self._packed(), self._out, balls.force, balls.torque_angular)

    def renumber(self, keep):
        """Drop the bonds of removed balls; returns the strain energy they held [J]."""
        gone = ~(keep[self.pairs[:, 0]] & keep[self.pairs[:, 1]])
        held = float(self.strain_energies()[gone & (self.mode == INTACT)].sum())
        new_index = np.cumsum(keep) - 1
        for name in ("props", "mode", "normal_force", "shear_force", "bending", "twist",
                     "broke_at", "broke_where"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[~gone]))
        self.pairs = new_index[self.pairs[~gone]]
        self._out = tuple(np.ascontiguousarray(a[~gone]) for a in self._out)
        self.__dict__.pop("_pack", None)
        return held

    # ---------------------------------------------------------------- views
    @property
    def intact(self):
        return self.mode == INTACT

    @property
    def intact_count(self):
        return int(np.sum(self.mode == INTACT))

    @property
    def broken_count(self):
        return int(np.sum(self.mode != INTACT))

    @property
    def force(self):
        return self._out[0] * self.intact[:, None]

    @property
    def moment(self):
        m = (self.bending + self.twist[:, None] * self._out[3]) * self.intact[:, None]
        return m[:, 2] if self.dim == 2 else m

    def strain_energies(self):
        """Energy stored in each bond now [J] (0 for a broken one)."""
        A, I, J = sections(self.props[:, 5], self.dim)
        kn, ks = self.props[:, 0], self.props[:, 1]
        e = 0.5 * (self.normal_force ** 2 / (kn * A)
                   + np.sum(self.shear_force ** 2, axis=1) / (ks * A)
                   + np.sum(self.bending ** 2, axis=1) / (kn * I))
        if self.dim == 3:
            e += 0.5 * self.twist ** 2 / (ks * J)
        return e * self.intact


def sections(r, dim):
    """(A, I, J) of cements of radii ``r``, as arrays (NumPy twin of :func:`section`)."""
    if dim == 2:
        return 2.0 * r, 2.0 / 3.0 * r ** 3, np.ones_like(r)
    return np.pi * r * r, 0.25 * np.pi * r ** 4, 0.5 * np.pi * r ** 4


__all__ = ["ParallelBond", "Bonds", "bond_kernels", "section", "sections", "INTACT", "TENSILE", "SHEAR"]
