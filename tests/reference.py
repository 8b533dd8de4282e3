"""A slow, readable, plain-NumPy restatement of one explicit cycle of the engine.

This is a second statement of the method of the source study, Eq. (1)–Eq. (14), written
for people and for tests, not for speed: Python loops over contacts, one small NumPy
vector at a time. It imports nothing from ``granular``: it has its own closest points on
segments and triangles, its own cross products and its own stiffness rule. It only
*reads* its inputs from a :class:`granular.Scene` and a :class:`granular.LinearModel`
(see :meth:`Reference.from_scene`), so that the compiled engine can be checked against it
cycle by cycle (``tests/test_reference.py``).

Conventions
-----------
* Everything is 3D. A 2D scene is the plane z = 0 of 3D space: positions and velocities
  get z = 0, spins and moments point along z. Eq. (6)'s tangent t = (-n2, n1) is then
  z x n, and Eq. (10)'s M3 = e3jk r_j F_k is the z part of r x F.
* A contact joins body 1 and body 2. The normal ``n`` points from body 1 to body 2, the
  force ``F`` is the force on body 2 and body 1 gets ``-F`` (Eq. (10)); the stored shear
  force and rolling moment are those on body 2.
* Ball-ball: body 1 is the larger ball (the lower index when radii are equal), as in the
  engine. The physics does not depend on the choice, only the last bits of round-off.
* Ball-wall: the ball is body 1, the wall body 2. A wall is rigid, massless, does not
  spin and moves with its prescribed velocity.

One cycle (the velocity-Verlet form of PFC's centred differences)::

    1. half kick:  v += (F + F_d) dt / 2m,  w += (M + M_d) dt / 2I   Eq. (11)–Eq. (14)
    2. drift:      x += v dt                                          (fixed balls too)
    3. time:       t += dt; every wall moves by v_wall(t_old) dt; walls whose
                   ``remove_at`` has come are taken away
    4. contacts and forces at x(t + dt), with v(t + dt/2) and w(t + dt/2)  Eq. (1)–Eq. (10)
    5. half kick with the new forces and moments

``F_d = -alpha |F_k| sign(v_k)`` per component is PFC's local damping; fixed balls keep
their velocity and spin. Before the first cycle the forces at t = 0 are evaluated with
dt = 0: a contact present at t = 0 gets no shear or rolling increment. A wall's velocity
over a step is its velocity at the step's start (it enters the contacts' relative
velocity too), and ``fric = 0`` means no tangential force at all: no shear spring and no
shear dashpot (PFC keeps the shear dashpot in its dashpot modes 0 and 1).

Wall contacts. A ball can touch one wall at several places (the floor and a side of a
box); it touches it once where the wall's facets meet in a plane (a seam of a mesh): of
the touching facets of one wall the closest wins, and a farther touching facet whose
closest point lies in the tangent plane of a contact already found is the same contact.
History is kept per contact, keyed ``(ball, wall, facet)``; a contact that is new on
its facet takes over the history of the same wall's contact of the previous step on a
facet whose closest point now lies in its tangent plane (it crossed a seam).
"""
import math
from collections import Counter

import numpy as np

#: Two closest points lie in one tangent plane (a seam) when within this fraction of R.
SEAM_TOLERANCE = 1e-6


# ----------------------------------------------------------------------- vector helpers
def cross(a, b):
    """a x b of two 3-vectors, written out."""
    return np.array([a[1] * b[2] - a[2] * b[1],
                     a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def dot(a, b):
    return float(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])


def norm(a):
    return math.sqrt(dot(a, a))


def to_3d(a, dim):
    """(n, dim) -> (n, 3) with zero last components (2D lives in the z = 0 plane)."""
    a = np.asarray(a, dtype=float)
    out = np.zeros(a.shape[:-1] + (3,))
    out[..., :dim] = a
    return out


def turned_into_plane(vector, normal):
    """``vector`` turned into the plane normal to ``normal``, its length kept.

    The stored shear force (and rolling moment) lie in last step's contact plane; the
    plane turns with the contact, and the spring goes with it.
    """
    flat = vector - dot(vector, normal) * normal
    length = norm(flat)
    if length == 0.0:
        return flat
    return flat * (norm(vector) / length)


def rotated(vector, axis, angle):
    """``vector`` rotated by ``angle`` [rad] about the unit ``axis`` (Rodrigues)."""
    c = math.cos(angle)
    s = math.sin(angle)
    return vector * c + cross(axis, vector) * s + axis * (dot(axis, vector) * (1.0 - c))


def local_damping(f, v, alpha):
    """PFC's local damping: each component of ``f`` gets -alpha |f_k| sign(v_k)."""
    return f - alpha * np.abs(f) * np.sign(v)


# ----------------------------------------------------------------------- closest points
def closest_point_on_segment(p, a, b):
    """Closest point to ``p`` on the segment from ``a`` to ``b``."""
    ab = b - a
    s = dot(p - a, ab) / dot(ab, ab)
    s = min(max(s, 0.0), 1.0)
    return a + s * ab


def closest_point_on_triangle(p, a, b, c):
    """Closest point to ``p`` on the triangle ``abc``.

    Project ``p`` onto the triangle's plane; if the projection is inside (on the inner
    side of all three edges) it is the closest point, else the closest point is on the
    boundary: the nearest of the three edges' closest points.
    """
    normal = cross(b - a, c - a)
    normal = normal / norm(normal)
    q = p - dot(p - a, normal) * normal
    inside = all(dot(cross(v2 - v1, q - v1), normal) >= 0.0
                 for v1, v2 in ((a, b), (b, c), (c, a)))
    if inside:
        return q
    on_edges = [closest_point_on_segment(p, v1, v2) for v1, v2 in ((a, b), (b, c), (c, a))]
    return min(on_edges, key=lambda e: norm(e - p))


def closest_point_on_facet(p, facet):
    """Closest point on a facet: 2 vertices (a 2D segment) or 3 (a 3D triangle)."""
    if len(facet) == 2:
        return closest_point_on_segment(p, facet[0], facet[1])
    return closest_point_on_triangle(p, facet[0], facet[1], facet[2])


# ----------------------------------------------------------------------- the contact law
class Law:
    """The linear contact model's parameters, read from a model object.

    Stiffness (PFC's deformability rule unless ``kn`` is given directly)::

        kn = A emod / L,   ks = kn / kratio
        A = 2 r_bar (2D, unit thickness) or pi r_bar^2 (3D)
        ball-ball: r_bar = min(R1, R2), L = R1 + R2;   ball-wall: r_bar = L = R
    """

    def __init__(self, emod=None, kn=None, ks=None, kratio=1.0, fric=0.0, dp_nratio=0.0,
                 dp_sratio=0.0, dp_mode=0, rr_fric=0.0):
        self.emod, self.kn, self.ks, self.kratio = emod, kn, ks, kratio
        self.fric, self.dp_nratio, self.dp_sratio = fric, dp_nratio, dp_sratio
        self.dp_mode, self.rr_fric = dp_mode, rr_fric

    @classmethod
    def from_model(cls, model):
        return cls(emod=model.emod, kn=model.kn, ks=model.ks, kratio=model.kratio,
                   fric=model.fric, dp_nratio=model.dp_nratio, dp_sratio=model.dp_sratio,
                   dp_mode=model.dp_mode, rr_fric=model.rr_fric)

    def stiffness(self, r1, r2, dim):
        """(kn, ks) [N/m] of a ball-ball contact, or of a ball-wall one when r2 is None."""
        if self.emod is None:
            kn = self.kn
            ks = self.ks if self.ks is not None else kn / self.kratio
            return kn, ks
        if r2 is None:
            r_bar, length = r1, r1
        else:
            r_bar, length = min(r1, r2), r1 + r2
        area = 2.0 * r_bar if dim == 2 else math.pi * r_bar ** 2
        kn = area * self.emod / length
        return kn, kn / self.kratio


class Reference:
    """The state of a scene and the explicit cycle that advances it.

    Parameters
    ----------
    dim : {2, 3}
    pos, vel : (n, dim) [m], [m/s]
    omega : (n,) in 2D or (n, 3) in 3D [rad/s]
    radius, density : (n,) [m], [kg/m^3]
    fixed : (n,) bool
    gravity : (dim,) [m/s^2]
    walls : list of (facets (k, dim, dim), velocity t -> (dim,), remove_at or None)
    law : Law
    dt : float [s]
    local_damping : float
        PFC's local damping coefficient alpha.
    rotation : bool
        Whether balls spin.
    twist_rolling : bool
        Turn the stored rolling moment about the contact normal by the contact's mean
        spin about it, as the shear force is (default True, see :meth:`contact_law`).
    """

    def __init__(self, dim, pos, vel, omega, radius, density, fixed, gravity, walls, law,
                 dt, local_damping=0.0, rotation=True, twist_rolling=True):
        self.dim = dim
        n = len(radius)
        self.x = to_3d(pos, dim)
        self.v = to_3d(vel, dim)
        self.w = np.zeros((n, 3))                  # kept, but unused, without rotation
        if dim == 2:
            self.w[:, 2] = np.asarray(omega, dtype=float).reshape(n)
        else:
            self.w[:] = omega
        self.radius = np.array(radius, dtype=float)
        self.fixed = np.array(fixed, dtype=bool)
        # Eq. (14) and its sphere twin: discs of unit thickness, I = beta m R^2
        if dim == 2:
            self.mass = np.asarray(density) * math.pi * self.radius ** 2
            beta = 0.5
        else:
            self.mass = np.asarray(density) * 4.0 / 3.0 * math.pi * self.radius ** 3
            beta = 0.4
        self.inertia = beta * self.mass * self.radius ** 2
        self.gravity = to_3d(gravity, dim)
        self.walls = [dict(facets=to_3d(f, dim), velocity=vel_fn, remove_at=remove_at,
                           on=True) for f, vel_fn, remove_at in walls]
        self.wall_velocity = [to_3d(w["velocity"](0.0), dim) for w in self.walls]
        self.law = law
        self.dt = float(dt)
        self.alpha = float(local_damping)
        self.rotation = bool(rotation)
        self.twist_rolling = bool(twist_rolling)
        self.time = 0.0
        self.shear = {}          # (i, j) -> shear force on body j [N]
        self.roll = {}           # (i, j) -> rolling moment on body j [N m]
        self.wall_shear = {}     # (ball, wall, facet) -> shear force on the wall [N]
        self.wall_roll = {}      # (ball, wall, facet) -> rolling moment on the wall [N m]
        self.counts = Counter()  # which branches of the law ran (for the tests' checks)
        self.force = np.zeros((n, 3))
        self.moment = np.zeros((n, 3))
        self.contact_forces(dt=0.0)

    @classmethod
    def from_scene(cls, scene, model, dt, local_damping=0.0, twist_rolling=True):
        """A reference with the initial state of a :class:`granular.Scene`."""
        b = scene.balls
        walls = [(w.facets, w.velocity, w.remove_at) for w in scene.walls]
        return cls(scene.dim, b.pos, b.vel, b.omega, b.radius, b.density, b.fixed,
                   scene.gravity, walls, Law.from_model(model), dt, local_damping,
                   scene.rotation, twist_rolling)

    # ------------------------------------------------------------------- the state
    @property
    def pos(self):
        return self.x[:, :self.dim]

    @property
    def vel(self):
        return self.v[:, :self.dim]

    @property
    def omega(self):
        return self.w[:, 2] if self.dim == 2 else self.w

    @property
    def total_force(self):
        return self.force[:, :self.dim]

    @property
    def torque(self):
        return self.moment[:, 2] if self.dim == 2 else self.moment

    # ------------------------------------------------------------------- the cycle
    def cycle(self):
        """One explicit cycle (Fig. 1 of the source study)."""
        self.half_kick()                        # v(t + dt/2)
        self.x += self.v * self.dt              # x(t + dt)
        t_old = self.time
        self.time += self.dt
        for k, wall in enumerate(self.walls):  # walls move with their velocity of t_old
            if not wall["on"]:
                continue
            self.wall_velocity[k] = to_3d(wall["velocity"](t_old), self.dim)
            wall["facets"] = wall["facets"] + self.wall_velocity[k] * self.dt
            if wall["remove_at"] is not None and self.time >= wall["remove_at"]:
                wall["on"] = False
        self.contact_forces(self.dt)            # F(t + dt), M(t + dt)
        self.half_kick()                        # v(t + dt)

    def half_kick(self):
        """Eq. (11)–Eq. (14): m dv/dt = F + m g (in F), I dw/dt = M, over half a step.

        Balls are isotropic (I1 = I2 = I3), so Eq. (13) loses its gyroscopic terms.
        """
        h = 0.5 * self.dt
        for i in range(len(self.radius)):
            if self.fixed[i]:
                continue
            f = local_damping(self.force[i], self.v[i], self.alpha)
            self.v[i] = self.v[i] + f * (h / self.mass[i])               # Eq. (11)
            if self.rotation:
                m = local_damping(self.moment[i], self.w[i], self.alpha)
                self.w[i] = self.w[i] + m * (h / self.inertia[i])        # Eq. (12)–Eq. (14)

    # ------------------------------------------------------------------- forces
    def contact_forces(self, dt):
        """Total force and moment on every ball: gravity plus Eq. (1)–Eq. (10) per contact."""
        n = len(self.radius)
        self.force = self.mass[:, None] * self.gravity[None, :]          # Eq. (11): m g
        self.moment = np.zeros((n, 3))
        self.ball_ball_forces(dt)
        self.ball_wall_forces(dt)

    def spin(self, i):
        """Ball i's angular velocity as it enters the contact law (zero without rotation)."""
        return self.w[i] if self.rotation else np.zeros(3)

    def touching_pairs(self):
        """(body 1, body 2) of every touching pair: the larger ball is body 1."""
        pairs = []
        n = len(self.radius)
        for a in range(n):
            for b in range(a + 1, n):
                d = self.x[b] - self.x[a]
                reach = self.radius[a] + self.radius[b]
                if dot(d, d) < reach * reach:
                    pairs.append((b, a) if self.radius[b] > self.radius[a] else (a, b))
        return pairs

    def ball_ball_forces(self, dt):
        new_shear, new_roll = {}, {}
        for i, j in self.touching_pairs():
            r_i, r_j = self.radius[i], self.radius[j]
            dist = norm(self.x[j] - self.x[i])                            # Eq. (1)
            delta = r_i + r_j - dist                                      # Eq. (2)
            normal = (self.x[j] - self.x[i]) / dist
            contact = self.x[i] + (r_i - 0.5 * delta) * normal            # Eq. (3)
            w_i, w_j = self.spin(i), self.spin(j)
            v_c1 = self.v[i] + cross(w_i, contact - self.x[i])
            v_c2 = self.v[j] + cross(w_j, contact - self.x[j])
            kn, ks = self.law.stiffness(r_i, r_j, self.dim)
            m_eff = self.mass[i] * self.mass[j] / (self.mass[i] + self.mass[j])
            r_eff = r_i * r_j / (r_i + r_j)
            force, shear, moment_r = self.contact_law(
                normal, delta, v_c2 - v_c1, w_i, w_j,
                self.shear.get((i, j), np.zeros(3)), self.roll.get((i, j), np.zeros(3)),
                kn, ks, m_eff, r_eff, dt)
            self.counts["ball-ball"] += 1
            new_shear[(i, j)] = shear
            new_roll[(i, j)] = moment_r
            self.force[i] -= force                                        # Eq. (10)
            self.force[j] += force
            if self.rotation:
                self.moment[i] += cross(contact - self.x[i], -force) - moment_r
                self.moment[j] += cross(contact - self.x[j], force) + moment_r
        self.shear, self.roll = new_shear, new_roll

    def wall_contacts(self, i, k):
        """The contacts of ball ``i`` with wall ``k``.

        Returns (contacts, points): ``contacts`` a list of ``(facet, point, dist)``, one
        per place the ball touches the wall, and ``points`` the closest point of every
        facet of the wall (for the history's hand-over across seams).
        """
        x, r = self.x[i], self.radius[i]
        points = [closest_point_on_facet(x, f) for f in self.walls[k]["facets"]]
        touching = sorted((norm(q - x), f) for f, q in enumerate(points) if norm(q - x) < r)
        contacts = []
        for dist, f in touching:                                  # closest first
            q = points[f]
            same = False
            for _, q_c, d_c in contacts:
                n_c = (q_c - x) / d_c
                if abs(dot(q - q_c, n_c)) < SEAM_TOLERANCE * r:   # in its tangent plane
                    same = True
                    break
            if same:
                self.counts["seam"] += 1
            else:
                contacts.append((f, q, dist))
        return contacts, points

    def ball_wall_forces(self, dt):
        new_shear, new_roll = {}, {}
        for i in range(len(self.radius)):
            x, r = self.x[i], self.radius[i]
            for k, wall in enumerate(self.walls):
                if not wall["on"]:
                    continue
                contacts, points = self.wall_contacts(i, k)
                for f, q, dist in contacts:
                    normal = (q - x) / dist                       # ball centre -> wall
                    delta = r - dist                              # Eq. (2), ball-wall
                    contact = x + (r - 0.5 * delta) * normal      # Eq. (3)
                    v_c1 = self.v[i] + cross(self.spin(i), contact - x)
                    v_c2 = self.wall_velocity[k]                  # walls do not spin
                    key = self.wall_history_key(i, k, f, q, normal, points,
                                                [c[0] for c in contacts])
                    kn, ks = self.law.stiffness(r, None, self.dim)
                    force, shear, moment_r = self.contact_law(
                        normal, delta, v_c2 - v_c1, self.spin(i), np.zeros(3),
                        self.wall_shear.get(key, np.zeros(3)),
                        self.wall_roll.get(key, np.zeros(3)),
                        kn, ks, self.mass[i], r, dt)
                    self.counts["ball-wall"] += 1
                    new_shear[(i, k, f)] = shear
                    new_roll[(i, k, f)] = moment_r
                    self.force[i] -= force                        # Eq. (10): wall gets +F
                    if self.rotation:
                        self.moment[i] += cross(contact - x, -force) - moment_r
        self.wall_shear, self.wall_roll = new_shear, new_roll

    def wall_history_key(self, i, k, f, q, normal, points, current):
        """The key of last step's history of this wall contact (on facet ``f``).

        Its own if the contact was on ``f`` last step; else that of the same wall's
        contact of last step on a facet (not one of this step's ``current`` contact
        facets) whose closest point lies in this contact's tangent plane: the contact
        crossed a seam. Else None: a new contact, with no history.
        """
        if (i, k, f) in self.wall_shear:
            return (i, k, f)
        for (ball, wall, g) in self.wall_shear:
            if ball == i and wall == k and g not in current and \
                    abs(dot(points[g] - q, normal)) < SEAM_TOLERANCE * self.radius[i]:
                self.counts["seam hand-over"] += 1
                return (i, k, g)
        return None

    def contact_law(self, normal, delta, v_rel, w_1, w_2, shear, roll, kn, ks, m_eff,
                    r_eff, dt):
        """PFC's linear law with dashpots and rolling resistance, Eq. (4)–Eq. (9).

        Parameters: the unit ``normal`` from body 1 to body 2, the overlap ``delta``
        (Eq. (2)), ``v_rel`` the velocity of body 2's contact point relative to body 1's
        (Eq. (6)), the spins ``w_1``, ``w_2``, last step's shear force and rolling moment
        on body 2, the stiffnesses, the effective mass and the rolling radius R_eff.

        Returns the force on body 2 (Eq. (4)), the new shear spring force and the new
        rolling moment on body 2.

        Both stored quantities are first turned into the current contact plane (its
        normal has moved since the last step), then turned about the normal by the
        bodies' mean spin about it, ((w_1 + w_2) / 2 . n) dt: a pair spinning rigidly
        about its line of centres carries them along. (The two turns commute.) The
        rolling moment's second turn is skipped unless ``twist_rolling``.
        """
        law = self.law
        f_n = kn * delta                                          # Eq. (5), the spring
        v_n = dot(v_rel, normal)
        f_dash = 0.0
        if law.dp_nratio > 0.0:
            f_dash = -2.0 * law.dp_nratio * math.sqrt(m_eff * kn) * v_n
            if law.dp_mode in (1, 3) and f_n + f_dash < 0.0:     # no tension
                f_dash = -f_n
                self.counts["no-tension"] += 1
        force = (f_n + f_dash) * normal                           # Eq. (4), normal part
        new_shear = np.zeros(3)
        if law.fric > 0.0:
            v_t = v_rel - v_n * normal                            # Eq. (6)
            s = turned_into_plane(shear, normal)
            s = rotated(s, normal, 0.5 * dot(w_1 + w_2, normal) * dt)
            s = s - ks * v_t * dt                                 # Eq. (7)–Eq. (8)
            f_max = law.fric * f_n                                # Eq. (9)
            sliding = norm(s) > f_max
            if sliding:
                s = s * (f_max / norm(s))
            self.counts["sliding" if sliding else "sticking"] += 1
            new_shear = s
            force = force + s
            if law.dp_sratio > 0.0:
                if sliding and law.dp_mode in (2, 3):
                    self.counts["shear dashpot off"] += 1
                else:
                    force = force - 2.0 * law.dp_sratio * math.sqrt(m_eff * ks) * v_t
        new_roll = np.zeros(3)
        if law.rr_fric > 0.0 and law.fric > 0.0 and self.rotation:
            # PFC rrlinear: a spring k_r = ks R_eff^2 on the relative bending rotation,
            # capped at mu_r R_eff F_n (the normal spring force)
            k_r = ks * r_eff ** 2
            m = turned_into_plane(roll, normal)
            if self.twist_rolling:
                m = rotated(m, normal, 0.5 * dot(w_1 + w_2, normal) * dt)
            w_rel = w_2 - w_1
            w_bend = w_rel - dot(w_rel, normal) * normal
            m = m - k_r * w_bend * dt
            m_max = law.rr_fric * r_eff * f_n
            if norm(m) > m_max:
                m = m * (m_max / norm(m))
                self.counts["rolling limit"] += 1
            new_roll = m
        return force, new_shear, new_roll
