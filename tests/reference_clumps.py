"""The plain-NumPy reference (``reference.py``) extended to clumps: rigid pebble groups.

A second statement of a clump's law of motion, written for people: rotation *matrices*
(the engine keeps quaternions), Rodrigues' formula for every turn, loops over clumps. It
imports nothing from ``granular``; it reads a clump's mass, centroid, principal moments and
starting orientation from the scene (as the base class reads radii and densities), and
checks them elsewhere (tests/test_massprops.py).

Per clump, with A the rotation body -> scene, I the principal moments, L the angular
momentum (scene frame)::

    F = m g + sum_p (F_p - m g),   M = sum_p M_p + (x_p - x) x (F_p - m g)   Eq. (10)
    half kick:   v += F dt / 2m,   L += M dt / 2        (with local damping, as for balls)
    drift:       x += v dt;  A <- free rotation over dt at constant L:
                 turns about body axes 1, 2, 3, 2, 1 for dt/2, dt/2, dt, dt/2, dt/2, each by
                 phi = pi_k h / I_k, pi = A^T L (A <- A R_k(phi), pi <- R_k(-phi) pi)
    pebbles:     x_p = x + A b_p,   v_p = v + w x (A b_p),   w_p = w = A I^-1 A^T L

Pebbles of one clump are never a contact; a pebble's mass in its contacts (the dashpot's
effective mass) is its clump's, as in PFC.
"""
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))   # tests/ is not a package
from reference import Reference, cross, local_damping, to_3d  # noqa: E402


def rodrigues(axis, angle):
    """The rotation matrix by ``angle`` about the unit vector ``axis``."""
    k = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


def matrix_of(q):
    """Rotation matrix of the unit quaternion (w, x, y, z), from its axis and angle."""
    q = np.asarray(q, dtype=float)
    s = np.linalg.norm(q[1:])
    if s == 0.0:
        return np.eye(3)
    return rodrigues(q[1:] / s, 2.0 * np.arctan2(s, q[0]))


class ClumpReference(Reference):
    """:class:`Reference` with the scene's clumps moved as rigid bodies."""

    @classmethod
    def from_scene(cls, scene, model, dt, local_damping=0.0, twist_rolling=True):
        ref = super().from_scene(scene, model, dt, local_damping, twist_rolling)
        c = scene.clumps
        ref.clump_of = np.full(len(ref.radius), -1)
        ref.clumps = []
        for k in range(len(c)):
            A = matrix_of(c.quat[k])
            centre = to_3d(np.asarray(c.centroid[k])[None, :], scene.dim)[0]
            peb = np.asarray(c.pebbles[k])
            ref.clump_of[peb] = k
            moments = np.asarray(c.principal[k], dtype=float)
            w = np.asarray(c.omega[k], dtype=float)
            ref.clumps.append(dict(
                pebbles=peb, mass=float(c.mass[k]), I=moments, A=A, x=centre,
                v=to_3d(np.asarray(c.vel[k])[None, :], scene.dim)[0],
                L=A @ (moments * (A.T @ w)), w=w, body=(ref.x[peb] - centre) @ A))
            ref.mass[peb] = float(c.mass[k])
        ref.contact_forces(dt=0.0)         # again: the pebbles' masses are their clump's
        return ref

    def touching_pairs(self):
        clump_of = getattr(self, "clump_of", None)          # None while the base starts
        return [(i, j) for i, j in super().touching_pairs()
                if clump_of is None or clump_of[i] < 0 or clump_of[i] != clump_of[j]]

    @property
    def clump_pos(self):
        return np.array([c["x"][:self.dim] for c in self.clumps])

    @property
    def clump_omega(self):
        w = np.array([c["w"] for c in self.clumps])
        return w[:, 2] if self.dim == 2 else w

    # ------------------------------------------------------------------- the cycle
    def cycle(self):
        self.half_kick()
        free = self.clump_of < 0
        self.x[free] += self.v[free] * self.dt
        for c in self.clumps:
            c["x"] = c["x"] + c["v"] * self.dt
            if self.rotation:
                self.free_rotation(c)
            self.place_pebbles(c)
        self.time += self.dt
        for k, wall in enumerate(self.walls):
            if wall["on"]:
                self.wall_velocity[k] = to_3d(wall["velocity"](self.time - self.dt), self.dim)
                wall["facets"] = wall["facets"] + self.wall_velocity[k] * self.dt
        self.contact_forces(self.dt)
        self.half_kick()

    def half_kick(self):
        pebble = self.clump_of >= 0
        fixed = self.fixed.copy()
        self.fixed = self.fixed | pebble                    # the base kicks the free balls
        super().half_kick()
        self.fixed = fixed
        h = 0.5 * self.dt
        for c in self.clumps:
            weight = c["mass"] * self.gravity
            F, M = weight.copy(), np.zeros(3)
            for p in c["pebbles"]:
                f_contact = self.force[p] - weight
                F += f_contact
                M += self.moment[p] + cross(self.x[p] - c["x"], f_contact)
            F = local_damping(F, c["v"], self.alpha)
            c["v"] = c["v"] + F * (h / c["mass"])                      # Eq. (11)
            if self.rotation:
                c["L"] = c["L"] + local_damping(M, c["w"], self.alpha) * h   # Eq. (13)
                c["w"] = c["A"] @ ((c["A"].T @ c["L"]) / c["I"])
            self.place_pebbles(c, move=False)

    def free_rotation(self, c):
        pi = c["A"].T @ c["L"]
        A = c["A"]
        for k, share in ((0, 0.5), (1, 0.5), (2, 1.0), (1, 0.5), (0, 0.5)):
            phi = pi[k] * share * self.dt / c["I"][k]
            axis = np.eye(3)[k]
            A = A @ rodrigues(axis, phi)
            pi = rodrigues(axis, -phi) @ pi
        c["A"] = A
        c["w"] = A @ (pi / c["I"])

    def place_pebbles(self, c, move=True):
        for p, b in zip(c["pebbles"], c["body"]):
            r = c["A"] @ b if move else self.x[p] - c["x"]
            if move:
                self.x[p] = c["x"] + r
            self.v[p] = c["v"] + cross(c["w"], r)
            self.w[p] = c["w"] if self.rotation else 0.0
