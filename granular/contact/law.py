"""The contact-law protocol: what a law declares so that the engine can use it unchanged.

A contact law is a validated, immutable parameter object (a subclass of
:class:`ContactLaw`) plus a compiled response registered for its parameter record. The
engine (cycle, neighbours, motion, the per-contact sequence of
:mod:`granular.contact.sequence`) knows only this protocol, so a new law is a new module
and its tests:

1. ``params()`` returns the law's parameters as a :func:`~collections.namedtuple` of
   floats (its *record*). The record's class identifies the law inside compiled code.
   Every record has the fields ``dp_nratio`` and ``dp_sratio`` (0 when the law has no
   normal / shear dashpot): the sequence estimates the synchronised velocity that books
   dashpot losses only where one is on.
2. ``history_columns(dim)`` names the per-contact history the law keeps and its width,
   in the order of the slab, e.g. ``(("shear", dim), ("rolling", 1 or 3))``.
3. ``stiffness(r1, r2, dim)`` gives ``(k_n, k_s)`` [N/m] arrays for the timestep
   estimate (``r2 < 0`` marks a ball-facet contact), ``tangent_stiffness(r1, r2, dim,
   overlap)`` at given overlaps (the same by default; a nonlinear law overrides it);
   ``timestep_factor()`` how much the
   law's dashpots shorten it; ``stored_energy(...)`` the strain energy of contacts.
4. ``friction`` and ``rolling`` say which sub-models are on, so kernels are compiled for
   exactly the physics a scene uses.
5. The compiled response: an overload of :func:`respond` for the law's record type,
   registered with :func:`register_response`. It runs the law's sub-models in the fixed
   order normal, damping, tangential, rolling (room for a bond) on one contact.
"""
import abc
import dataclasses

from numba.core import types
from numba.extending import overload

from ..errors import InputError


def respond(law, contact, history, src, dst, dt, dim, friction, rotation, rolling):
    """The compiled response of a contact law to one contact (Eq. (4)–Eq. (9)).

    Each law overloads it for its own parameter record (see :func:`register_response`);
    in plain Python (``NUMBA_DISABLE_JIT=1``) it calls the registered response.

    Parameters
    ----------
    law : namedtuple
        The law's record (``ContactLaw.params()``).
    contact : :class:`granular.contact.sequence.Contact`
        The contact's geometry and kinematics: ``normal`` (from body 1 to body 2),
        ``delta`` (overlap, Eq. (2)), ``v_rel`` (velocity of body 2 relative to body 1 at the
        contact point, Eq. (6)), ``v_sync``, the spins, radii (``r_2 < 0``: a facet),
        ``m_eff`` and ``v_centres`` (body 2's velocity minus body 1's over the step's
        drift, no spin: the centres one step ago were x - v dt, from which a law that books
        energy with the overlap one step before, as :mod:`granular.contact.hertz` does,
        computes it).
    history : (p, width) array
        The history slab; the law reads row ``src`` and writes row ``dst`` (a wall contact
        that moved across a mesh seam carries its history from one row to another).

    Returns
    -------
    force : 3-tuple [N]
        Force on body 2 (body 1 gets minus it, Eq. (10)).
    moment : 3-tuple [N m]
        A moment on body 2 beyond that of the force (rolling resistance); body 1 gets minus it.
    fn_spring : float [N]
        The normal spring force (the rolling and Coulomb limits scale with it).
    e_strain, e_slip, e_dash : float [J]
        Strain energy stored in the contact now, energy lost to slip and to dashpots in
        this step.
    """
    # Compiled code never gets here (the overload is compiled in); this is the plain-Python
    # path of NUMBA_DISABLE_JIT=1.
    return _RESPONSES[type(law)](law, contact, history, src, dst, dt, dim, friction,
                                 rotation, rolling)


#: record class -> its compiled response (for the plain-Python path).
_RESPONSES = {}


def register_response(record_class, response):
    """Make ``response`` the compiled response of laws whose record is ``record_class``.

    ``response`` is a compiled (``@inline``) function with the signature of
    :func:`respond`.
    """
    _RESPONSES[record_class] = response

    @overload(respond, jit_options={"forceinline": True})
    def _respond(law, contact, history, src, dst, dt, dim, friction, rotation, rolling):
        if isinstance(law, types.BaseNamedTuple) and law.instance_class is record_class:
            return lambda law, contact, history, src, dst, dt, dim, friction, rotation, \
                rolling: response(law, contact, history, src, dst, dt, dim, friction,
                                  rotation, rolling)
        return None
    return response


class ContactLaw(abc.ABC):
    """Base of every contact law: validated on construction, immutable after.

    Subclasses are frozen dataclasses that check their fields in ``__post_init__``.
    """

    #: True when the law carries a shear force (and so shear history).
    friction = False
    #: True when the law resists rolling (and so keeps a rolling-moment history).
    rolling = False

    @abc.abstractmethod
    def params(self):
        """The law's record for the compiled kernels (a namedtuple of floats)."""

    @abc.abstractmethod
    def history_columns(self, dim):
        """``((name, width), ...)`` of the per-contact history, in slab order."""

    @abc.abstractmethod
    def stiffness(self, r1, r2, dim):
        """``(k_n, k_s)`` [N/m] arrays for radii arrays (``r2 < 0``: ball-facet)."""

    def tangent_stiffness(self, r1, r2, dim, overlap):
        """``(k_n, k_s)`` [N/m] of contacts with overlaps ``overlap`` [m]: the stiffness
        of :meth:`stiffness` unless the law's depends on the overlap."""
        return self.stiffness(r1, r2, dim)

    def timestep_factor(self):
        """Factor (<= 1) by which the law's dashpots shorten the critical timestep."""
        return 1.0

    @abc.abstractmethod
    def stored_energy(self, delta, r1, r2, history, dim):
        """Strain energy [J] of contacts with overlaps ``delta`` and their history rows."""

    def replace(self, **changes):
        """A new law with ``changes`` applied, validated like a new one."""
        try:
            return dataclasses.replace(self, **changes)
        except TypeError as error:
            raise InputError(f"{type(self).__name__}.replace: {error}") from None

    def columns(self, dim):
        """``{name: slice}`` of the history slab (see :meth:`history_columns`)."""
        return column_slices(self.history_columns(dim))


def shear_and_rolling(law, dim):
    """The history layout of a law with a shear spring and a rolling spring: ``shear``
    (dim columns) when ``law.friction``, then ``rolling`` (1 in 2D, 3 in 3D) when
    ``law.rolling``."""
    out = ()
    if law.friction:
        out += (("shear", dim),)
    if law.rolling:
        out += (("rolling", 1 if dim == 2 else 3),)
    return out


def column_slices(columns):
    """``{name: slice}`` of a slab laid out as ``((name, width), ...)``."""
    out = {}
    start = 0
    for name, width in columns:
        out[name] = slice(start, start + width)
        start += width
    return out


__all__ = ["ContactLaw", "respond", "register_response", "column_slices", "shear_and_rolling"]
