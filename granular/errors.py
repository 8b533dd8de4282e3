"""Exceptions raised by granular: every message names what is wrong and how to fix it."""
import math
import operator

import numpy as np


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


def checked_int(owner, name, value, *, low=None, high=None, fix=""):
    """``value`` as an int, or an :class:`InputError` naming ``owner`` and ``name``.

    Integers (numpy's too) and floats with an integral value are taken; 1.5, booleans,
    strings and NaN are refused; ``low`` and ``high`` are the least and greatest values
    allowed."""
    number = value
    if isinstance(value, float) and value.is_integer():
        number = int(value)
    try:
        if isinstance(value, (bool, str, bytes)):
            raise TypeError
        number = int(operator.index(number))
    except TypeError:
        raise InputError(f"{owner}: {name}={value!r} is not a whole number (an integer). "
                         f"{fix}".rstrip()) from None
    if (low is not None and number < low) or (high is not None and number > high):
        span = (f"between {low} and {high}" if low is not None and high is not None
                else f">= {low}" if low is not None else f"<= {high}")
        raise InputError(f"{owner}: {name}={number} must be {span}. {fix}".rstrip())
    return number


def checked_array(owner, name, value, *, shape=None, shape_text=None, dtype=float,
                  finite=True, items="entries", fix=""):
    """``value`` as a new numpy array of ``dtype``, or an :class:`InputError` that names
    ``owner`` and ``name`` (never numpy's own conversion error).

    Ragged nesting, strings, ``None`` and (for numbers) booleans are refused. ``shape``:
    a tuple whose ``None`` entries take any length (checked only when given; its text in
    the message is ``shape_text``, by default the tuple with ``n`` for ``None``).
    ``finite``: refuse NaN and inf, naming the first offending ``items`` (indices along
    the first axis)."""
    fix = f" {fix}" if fix else ""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):
        raise InputError(f"{owner}: {name} could not be read as an array (ragged nesting "
                         f"or mixed types?); got {_short(value)}.{fix}") from None
    wanted = np.dtype(dtype)
    if raw.dtype.kind not in ("b" if wanted.kind == "b" else "biuf"):
        kind = "True/False flags" if wanted.kind == "b" else "numbers"
        raise InputError(f"{owner}: {name} must be {kind}; got {_short(value)}"
                         f" (dtype {raw.dtype}).{fix}")
    if wanted.kind != "b" and raw.dtype.kind == "b":
        raise InputError(f"{owner}: {name} must be numbers, not True/False; got "
                         f"{_short(value)}.{fix}")
    arr = np.array(raw, dtype=wanted)
    if shape is not None and (arr.ndim != len(shape) or any(
            want is not None and got != want for got, want in zip(arr.shape, shape))):
        text = shape_text or "(" + ", ".join("n" if s is None else str(s) for s in shape) \
            + ("," if len(shape) == 1 else "") + ")"
        raise InputError(f"{owner}: {name} must have shape {text}; got {arr.shape}.{fix}")
    if finite and wanted.kind == "f" and not np.all(np.isfinite(arr)):
        rows = ~np.isfinite(arr).reshape(arr.shape[0], -1).all(axis=1) if arr.ndim else None
        where = f" at {items} {np.flatnonzero(rows)[:5].tolist()}" if arr.ndim else ""
        raise InputError(f"{owner}: {name} has NaN or inf{where}; give finite values.{fix}")
    return arr


def _short(value, limit=60):
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."
