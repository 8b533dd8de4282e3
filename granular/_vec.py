"""The only module that knows the dimension.

Everything dimension-dependent lives here, so that every law in granular is written once.
Inside kernels a vector is a 3-tuple ``(x, y, z)`` of floats: in 2D the third component is
0 and an angular quantity is ``(0, 0, w)``. With ``dim`` a compile-time constant, numba/LLVM
fold the zero components away, so the 2D code does 2D work.

2D conventions (PFC2D): discs of unit thickness, tangent ``t = (-n2, n1)``,
``omega x r = omega (-r2, r1)``, moment ``M3 = r1 F2 - r2 F1`` (Eq. (10)).
"""
import math

import numpy as np

from ._jit import inline

#: Length of the angular arrays (omega, torque) per ball: 1 in 2D, 3 in 3D.
ANGULAR_DIM = {2: 1, 3: 3}


def angular_dim(dim):
    """Number of angular components per ball: 1 (2D, about z) or 3 (3D)."""
    return ANGULAR_DIM[dim]


def angular_view(a, dim):
    """An (n, 1) or (n, 3) angular array as users see it: (n,) about z in 2D (a view)."""
    return a[:, 0] if dim == 2 else a


def vertical(value, dim):
    """A vector along the last (vertical) axis: (0, value) in 2D, (0, 0, value) in 3D."""
    out = [0.0] * dim
    out[-1] = float(value)
    return tuple(out)


def ball_volume(radius, dim):
    """Volume of a ball [m^3]: disc of unit thickness pi R^2 * 1 (2D), sphere 4/3 pi R^3 (3D)."""
    radius = np.asarray(radius, dtype=float)
    return np.pi * radius**2 if dim == 2 else 4.0 / 3.0 * np.pi * radius**3


def inertia_factor(dim):
    """beta in I = beta m R^2 (Eq. (14)): 1/2 for a disc, 2/5 for a sphere."""
    return 0.5 if dim == 2 else 0.4


def contact_area(r_bar, dim):
    """Cross-section A of the linear model's deformability rule: 2 r t (t = 1) in 2D, pi r^2 in 3D."""
    return 2.0 * r_bar if dim == 2 else math.pi * r_bar * r_bar


@inline
def area_of(r_bar, dim):
    """Compiled twin of :func:`contact_area` for use inside kernels."""
    if dim == 2:
        return 2.0 * r_bar
    return math.pi * r_bar * r_bar


@inline
def load(a, i, dim):
    """Row ``i`` of an (n, dim) array as a 3-tuple (z = 0 in 2D)."""
    if dim == 3:
        return (a[i, 0], a[i, 1], a[i, 2])
    return (a[i, 0], a[i, 1], 0.0)


@inline
def store(a, i, v, dim):
    """Write the 3-tuple ``v`` into row ``i`` of an (n, dim) array."""
    a[i, 0] = v[0]
    a[i, 1] = v[1]
    if dim == 3:
        a[i, 2] = v[2]


@inline
def load_angular(w, i, dim):
    """Row ``i`` of an angular array, (n, 1) in 2D or (n, 3) in 3D, as a 3-vector."""
    if dim == 3:
        return (w[i, 0], w[i, 1], w[i, 2])
    return (0.0, 0.0, w[i, 0])


@inline
def store_angular(w, i, v, dim):
    """Write the 3-vector ``v`` into row ``i`` of an angular array (2D keeps only z)."""
    if dim == 3:
        w[i, 0] = v[0]
        w[i, 1] = v[1]
        w[i, 2] = v[2]
    else:
        w[i, 0] = v[2]


@inline
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@inline
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@inline
def scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


@inline
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@inline
def cross(a, b):
    """a x b. In 2D with a = (0, 0, w): w (-b2, b1, 0); with both in-plane: (0, 0, a1 b2 - a2 b1)."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@inline
def norm(a):
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


ZERO = (0.0, 0.0, 0.0)


@inline
def load_angular_at(a, i, col, dim):
    """An angular 3-vector stored in row ``i`` of ``a`` from column ``col`` on
    (1 column in 2D, 3 in 3D): for history arrays that keep several quantities per row."""
    if dim == 3:
        return (a[i, col], a[i, col + 1], a[i, col + 2])
    return (0.0, 0.0, a[i, col])


@inline
def store_angular_at(a, i, col, v, dim):
    """Write an angular 3-vector into row ``i`` of ``a`` from column ``col`` on."""
    if dim == 3:
        a[i, col] = v[0]
        a[i, col + 1] = v[1]
        a[i, col + 2] = v[2]
    else:
        a[i, col] = v[2]
