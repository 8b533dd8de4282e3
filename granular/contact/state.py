"""Contact state: one object per kind of contact (ball-ball, ball-facet).

Each holds its candidate pairs (CSR rows, see :mod:`granular.neighbors`), the per-pair
buffers the force kernel writes, and a *history slab*: one row per candidate, whose
columns the contact law's sub-models declare (``law.history_columns(dim)``: the shear
force, dim columns; the rolling moment, 1 column in 2D, 3 in 3D; later a bond's state).
A state rebuilds its candidates, carries each pair's history over a rebuild (matched by
its key), renumbers when balls leave, and offers a read-only :class:`ContactView`.
"""
from collections import namedtuple

import numpy as np

from .. import _vec, neighbors
from .law import column_slices

#: What the ball-ball kernel reads and writes (p pairs, n balls).
#: ``other_start``/``other_pair`` are the transpose: the pairs in which ball i is ``j``.
PairArrays = namedtuple("PairArrays", "row_start other history force torque_other "
                                      "own_force own_torque other_start other_pair")
#: What the ball-facet kernel reads and writes (c candidates).
FacetArrays = namedtuple("FacetArrays", "row_start facet history point dist accepted "
                                        "force torque")


class ContactView:
    """A read-only snapshot of one kind of contact, taken between cycles.

    Attributes
    ----------
    kind : {'ball-ball', 'ball-facet'}
    pairs : (p, 2) int
        Body 1 and body 2 of each candidate: balls ``(i, j)``, or ``(ball, facet)``.
    wall : (p,) int or None
        The wall of each ball-facet candidate.
    touching : (p,) bool
        Candidates in contact now (for facets: the one accepted contact per wall seam).
    normal : (p, dim)
        Unit normal from body 1 to body 2 (Eq. (1)).
    overlap : (p,) [m]
        delta of Eq. (2) (negative: a gap).
    force : (p, dim) [N]
        Contact force on body 2 (body 1 gets minus it, Eq. (10)); zero where not touching.
    history : dict of name -> (p, width)
        The law's history columns (e.g. ``'shear'`` [N], ``'rolling'`` [N m]).
    clump : (p, 2) int for ball-ball, (p,) int for ball-facet
        The clump whose pebble each ball is (:mod:`granular.clumps`), -1 for a free ball.
    """

    def __init__(self, kind, pairs, wall, touching, normal, overlap, force, history,
                 clump):
        self.kind = kind
        self.pairs = _frozen(pairs)
        self.wall = None if wall is None else _frozen(wall)
        self.touching = _frozen(touching)
        self.normal = _frozen(normal)
        self.overlap = _frozen(overlap)
        self.force = _frozen(force)
        self.history = {name: _frozen(value) for name, value in history.items()}
        self.clump = _frozen(clump)

    def __len__(self):
        return self.pairs.shape[0]

    def __repr__(self):
        return (f"ContactView({self.kind}: {len(self)} candidates, "
                f"{int(self.touching.sum())} touching)")


class Contacts:
    """The contact views of a simulation: ``ball_ball`` and ``ball_facet``."""

    def __init__(self, ball_ball, ball_facet):
        self.ball_ball = ball_ball
        self.ball_facet = ball_facet

    def __repr__(self):
        return f"Contacts({self.ball_ball!r}, {self.ball_facet!r})"


def _frozen(a):
    a = np.array(a)
    a.flags.writeable = False
    return a


def owners_of(row_start):
    """The row (owner ball) of each entry of CSR rows ``row_start``."""
    return np.repeat(np.arange(row_start.shape[0] - 1), np.diff(row_start))


class _ContactState:
    """What both kinds share: ``arrays``, the named record, and ``packed``, the same
    arrays as a plain tuple for the kernels (numba types a plain tuple of arrays in
    about half the time of a named one: measured 0.8 against 1.6 us a call)."""

    arrays = property(lambda self: self._arrays)

    @arrays.setter
    def arrays(self, value):
        self._arrays = value
        self.packed = None if value is None else tuple(value)


class BallContacts(_ContactState):
    """Ball-ball contacts: a CSR half list of candidate pairs, buffers and history.

    Parameters
    ----------
    dim : {2, 3}
    columns : sequence of (name, width)
        The law's history columns (``law.history_columns(dim)``).
    rotation : bool
        Whether moments are kept.
    frozen : bool
        Whether pairs of sleeping balls are frozen (:mod:`granular.sleep`): each pair then
        keeps its strain energy and the moment on its owner in two more history columns,
        and its force and moments are carried over a rebuild with the history.
    """

    kind = "ball-ball"

    def __init__(self, dim, columns, rotation, frozen=False, clumps=None):
        #: The clumps, whose own pebbles are never a pair (None: no clumps).
        self.clumps = clumps if clumps is not None and len(clumps) else None
        if frozen:
            columns = tuple(columns) + (("strain", 1),) + (
                (("owner_moment", _vec.angular_dim(dim)),) if rotation else ())
        self.frozen = frozen
        self.dim = dim
        self.columns = column_slices(columns)
        self.width = sum(width for _, width in columns)
        self.rotation = rotation
        self.arrays = None
        self._cell = (None, None, None)

    def rebuild(self, pos, radius, skin):
        """New candidates within R_i + R_j + skin; history carried by pair key (i, j)."""
        old = self.arrays
        longest = int(np.max(np.diff(old.row_start))) if old is not None and \
            old.row_start.shape[0] > 1 else 0
        if self._cell[0] is not radius or self._cell[1] != skin:   # radii changed
            self._cell = (radius, skin, neighbors.cell_size_for(radius, skin)
                          if radius.shape[0] else 1.0)
        row_start, pair_j, other_start, other_pair = neighbors.ball_pairs(
            pos, radius, skin, cell=self._cell[2], capacity=longest + 4)
        if self.clumps is not None:
            row_start, pair_j, other_start, other_pair = _between_bodies(
                self.clumps.body, row_start, pair_j)
        n, p = pos.shape[0], pair_j.shape[0]
        ang = _vec.angular_dim(self.dim)
        history = np.zeros((p, self.width))
        force = np.zeros((p, self.dim))
        torque_other = np.zeros((p if self.rotation else 0, ang))
        if old is not None:
            carried = [(old.history, history)] if self.width else []
            if self.frozen:
                carried += [(old.force, force)] + (
                    [(old.torque_other, torque_other)] if self.rotation else [])
            for before, now in carried:
                neighbors.carry_history(old.row_start, old.other, before, row_start,
                                        pair_j, now)
        self.arrays = PairArrays(
            row_start=row_start, other=pair_j, history=history, force=force,
            torque_other=torque_other,
            own_force=np.zeros((n, self.dim)),
            own_torque=np.zeros((n if self.rotation else 0, ang)),
            other_start=other_start, other_pair=other_pair)

    def renumber(self, keep):
        """Drop the pairs of removed balls (``keep`` False), renumber the rest; only the
        pair list and history stay valid until the next :meth:`rebuild`."""
        a = self.arrays
        owner = owners_of(a.row_start)
        ok = keep[owner] & keep[a.other]
        new_index = np.cumsum(keep) - 1
        row_start = _compressed_rows(owner[ok], keep)
        other = np.ascontiguousarray(new_index[a.other[ok]], dtype=np.int32)
        self.arrays = a._replace(row_start=row_start, other=other, history=a.history[ok],
                                 force=a.force[ok], torque_other=a.torque_other[ok]
                                 if self.rotation else a.torque_other)

    def set_history(self, name, rows, value):
        """Set history column ``name`` of pairs ``rows`` (to prepare a contact in a test
        or lesson; the next cycle uses it)."""
        self.arrays.history[rows, self.columns[name]] = value

    def view(self, balls, body=None):
        """The :class:`ContactView` of the current candidates at the balls' positions
        (``body``: each ball's clump, -1 for a free ball)."""
        a = self.arrays
        body = _free(balls) if body is None else body
        i = owners_of(a.row_start)
        j = a.other.astype(np.int64)
        d = balls.pos[j] - balls.pos[i]
        dist = np.linalg.norm(d, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            normal = d / dist[:, None]
        overlap = balls.radius[i] + balls.radius[j] - dist
        return ContactView(self.kind, np.column_stack([i, j]), None, overlap > 0, normal,
                           overlap, a.force,
                           {k: a.history[:, s] for k, s in self.columns.items()},
                           np.column_stack([body[i], body[j]]))


class FacetContacts(_ContactState):
    """Ball-facet contacts: candidate facets of each ball, buffers and history.

    The history slab has the law's columns and one more, the was-active flag that lets a
    contact carry its history across a mesh seam.
    """

    kind = "ball-facet"

    def __init__(self, dim, columns, rotation):
        self.dim = dim
        self.columns = column_slices(columns)
        self.width = sum(width for _, width in columns) + 1
        self.rotation = rotation
        self.arrays = None

    def rebuild(self, pos, radius, skin, facets, facet_on):
        """New candidates within R + skin of an active facet; history carried by the key
        (ball, facet)."""
        old = self.arrays
        row_start, facet_of = neighbors.facet_candidates(pos, radius, skin, facets,
                                                         facet_on)
        c = facet_of.shape[0]
        history = np.zeros((c, self.width))
        if old is not None and old.facet.shape[0]:
            neighbors.carry_history(old.row_start, old.facet, old.history, row_start,
                                    facet_of, history)
        self.arrays = FacetArrays(
            row_start=row_start, facet=facet_of, history=history, point=np.zeros((c, self.dim)),
            dist=np.zeros(c), accepted=np.zeros(c, dtype=np.int8),
            force=np.zeros((c, self.dim)),
            torque=np.zeros((c if self.rotation else 0, _vec.angular_dim(self.dim))))

    def renumber(self, keep):
        """Drop the candidates of removed balls; see :meth:`BallContacts.renumber`."""
        a = self.arrays
        owner = owners_of(a.row_start)
        ok = keep[owner]
        self.arrays = a._replace(row_start=_compressed_rows(owner[ok], keep),
                                 facet=np.ascontiguousarray(a.facet[ok]),
                                 history=a.history[ok])

    def touching(self):
        """Mask of the candidates that are contacts now."""
        return self.arrays.accepted == 1

    def ball_of(self):
        """The ball of each candidate."""
        return owners_of(self.arrays.row_start)

    def view(self, balls, facet_wall, body=None):
        """The :class:`ContactView` of the current candidates (as of the last forces;
        ``body``: each ball's clump, -1 for a free ball)."""
        a = self.arrays
        body = _free(balls) if body is None else body
        ball = self.ball_of()
        with np.errstate(invalid="ignore", divide="ignore"):
            normal = (a.point - balls.pos[ball]) / a.dist[:, None]
        return ContactView(self.kind, np.column_stack([ball, a.facet]),
                           facet_wall[a.facet], self.touching(), normal,
                           balls.radius[ball] - a.dist, -a.force,
                           {k: a.history[:, s] for k, s in self.columns.items()}, body[ball])


def _free(balls):
    """Every ball a free one (no clump): -1 each."""
    return np.full(len(balls), -1, dtype=np.int64)


def _between_bodies(body, row_start, pair_j):
    """The candidate lists without the pairs of two pebbles of one clump (``body``: each
    ball's clump, -1 for a free ball)."""
    owner = owners_of(row_start)
    b = body[owner]
    ok = (b < 0) | (b != body[pair_j])
    n = row_start.shape[0] - 1
    rows = np.concatenate([[0], np.cumsum(np.bincount(owner[ok], minlength=n))])
    pair_j = np.ascontiguousarray(pair_j[ok])
    other_start, other_pair = neighbors.transpose(n, pair_j)
    return rows.astype(row_start.dtype), pair_j, other_start, other_pair


def _compressed_rows(owner_kept, keep):
    """CSR row starts of the kept balls from the (old) owner of each kept row entry."""
    counts = np.bincount(np.cumsum(keep)[owner_kept] - 1, minlength=int(keep.sum()))
    row_start = np.zeros(int(keep.sum()) + 1, dtype=np.int64)
    np.cumsum(counts, out=row_start[1:])
    return row_start


__all__ = ["BallContacts", "FacetContacts", "ContactView", "Contacts", "PairArrays", "FacetArrays"]
