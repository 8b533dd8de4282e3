"""Exceptions raised by granular: every message names what is wrong and how to fix it."""
import math


class GranularError(Exception):
    """Base class of granular's own errors."""


class InputError(GranularError, ValueError):
    """Bad input, found in Python before any compiled kernel runs."""


class StabilityError(GranularError, RuntimeError):
    """The run stopped because it would no longer be physically meaningful.

    Raised when a step moves a ball too far, an overlap grows beyond what the contact law
    can represent, or a value becomes NaN/inf. The simulation keeps the state it had at
    the end of the last completed step, so nothing computed is lost.
    """


class DomainError(GranularError, RuntimeError):
    """A ball left the model domain and the scene asked for an error (``on_exit='error'``)."""


class MissingExtraError(GranularError, ImportError):
    """A tool needs an optional dependency that is not installed.

    The engine needs only numpy, numba, matplotlib and tqdm; a tool that needs more
    (Dask for parallel sweeps, meshio for LIGGGHTS meshes) imports it when it runs, and
    says which *extra* of ``granular-dem`` installs it, e.g.
    ``pip install 'granular-dem[calibrate]'``. An ``ImportError``, so code that
    already catches one keeps working.
    """


def checked_number(owner, name, value, *, low=None, low_inclusive=True, fix=""):
    """``value`` as a finite float, or an :class:`InputError` that names ``owner`` and
    ``name`` (booleans and strings are refused; ``low`` is the least value allowed)."""
    if isinstance(value, bool):
        raise InputError(f"{owner}: {name}={value!r} is not a number. {fix}".rstrip())
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{owner}: {name}={value!r} is not a number. {fix}".rstrip()) from None
    if not math.isfinite(value):
        raise InputError(f"{owner}: {name}={value} must be finite. {fix}".rstrip())
    if low is not None and (value < low or (value == low and not low_inclusive)):
        rel = ">=" if low_inclusive else ">"
        raise InputError(f"{owner}: {name}={value} must be {rel} {low}. {fix}".rstrip())
    return value
