"""Restart files: a whole simulation in one file, saved and loaded bitwise.

``sim.save(path)`` writes, and :func:`load` reads back, everything the next cycle needs:
the balls (positions, velocities, spins, forces), the clumps' orientations and momenta,
every contact's history and the candidate lists in their order, the bonds, the walls where
they are and their prescribed motion, the pending events, the sleep states, the energy
ledger, time and step count. So N cycles, save, load, N cycles give bitwise the cycles of
an uninterrupted run of 2N.

The file is one header line of JSON after a magic line, then the state (a pickle, protocol
5). The header carries the file format, the granular version, and a SHA-256 of the state:
a file from another format or version, or one cut short or damaged, is refused with a
:class:`RestartError` that says so. It is written to a temporary file beside ``path`` and
renamed over it, so a process killed while writing leaves the previous file whole.

Compiled kernels are not stored: each is saved as the factory call that made it
(``granular._jit.RECIPES``) and made again (or read from numba's cache) on load.
A pickle runs code when it is loaded: load only restart files you trust (your own).

Prescribed wall motions must be data to be saved (a constant velocity,
:class:`granular.walls.lift`, any picklable class); so must events (the package's
:class:`granular.events.Event` s): a function of the user's scheduled with ``sim.at`` is
refused at save, to be re-attached after load (``sim.at(t, action)``).
"""
import hashlib
import io
import json
import os
import pathlib
import pickle
import warnings

import numba
from numba.core.dispatcher import Dispatcher

from . import _jit
from .errors import GranularError, InputError, checked_int

#: The layout of a restart file; a file of another format is refused.
FORMAT = 1
MAGIC = b"granular restart\n"

__all__ = ["save", "load", "read", "RestartError", "FORMAT"]


class RestartError(GranularError, ValueError):
    """A restart file that cannot be read: not one, damaged, or from another version."""


def save(sim, path, meta=None, drop_user_events=False):
    """Write ``sim`` to the restart file ``path`` (atomically); returns the path.

    ``meta``: a picklable dict stored beside the simulation (a job's own state, read back
    by :func:`read`). ``drop_user_events=True`` saves without the pending events that are
    the user's own functions (re-attach them after load) instead of refusing.
    """
    path = pathlib.Path(path)
    if not path.parent.is_dir():
        raise InputError(f"save: the folder of path={str(path)!r} does not exist; create "
                         "it first.")
    _check_saveable(sim, drop_user_events)
    events = sim.events.pending
    if drop_user_events:
        sim.events.pending = [e for e in events if e not in sim.events.users()]
    try:
        payload = _dumps({"sim": sim, "meta": meta})
    finally:
        sim.events.pending = events
    header = dict(format=FORMAT, granular=_version(), engine=_jit.CACHE_DIR[-12:],
                  dim=sim.dim, balls=len(sim.balls), time=sim.time, steps=sim.steps,
                  bytes=len(payload), sha256=hashlib.sha256(payload).hexdigest())
    _write_atomically(path, MAGIC + json.dumps(header).encode() + b"\n" + payload)
    return path


def read(path, threads=None):
    """``(sim, meta)`` from the restart file ``path`` (see :func:`save`)."""
    threads = _threads_asked(threads)
    header, payload = _read_checked(pathlib.Path(path))
    try:
        state = _Unpickler(io.BytesIO(payload)).load()
    except Exception as error:   # a class or function that this granular no longer has
        raise RestartError(
            f"load: {str(path)!r} was written by granular {header['granular']} and cannot "
            f"be read by this one ({type(error).__name__}: {error}).") from None
    sim = state["sim"]
    if header.get("engine") != _jit.CACHE_DIR[-12:]:
        warnings.warn(f"load: {str(path)!r} was written by another build of granular's "
                      "kernels; the run continues, but not bitwise as it would have.",
                      stacklevel=3)
    sim.threads = min(sim.threads, numba.config.NUMBA_NUM_THREADS) if threads is None \
        else threads
    return sim, state["meta"]


def load(path, threads=None):
    """The :class:`~granular.cycle.Simulation` saved in ``path`` by ``sim.save(path)``.

    ``threads``: the kernels' thread count from now on (default: as saved, at most
    numba's). Continuing gives bitwise the results the saved run would have given.
    """
    return read(path, threads)[0]


# ---------------------------------------------------------------------- saving
class _Pickler(pickle.Pickler):
    """Compiled kernels are written as the factory call that made them."""

    def persistent_id(self, obj):
        if isinstance(obj, Dispatcher):
            recipe = _jit.RECIPES.get(id(obj))
            if recipe is None:
                raise InputError(f"save: the simulation holds a compiled function "
                                 f"{obj.py_func.__qualname__} that granular did not make; "
                                 "a restart file can hold only granular's own kernels.")
            return recipe
        return None


class _Unpickler(pickle.Unpickler):
    def persistent_load(self, recipe):
        return _jit.remake(*recipe)


def _dumps(state):
    out = io.BytesIO()
    try:
        _Pickler(out, protocol=5).dump(state)
    except (pickle.PicklingError, TypeError, AttributeError) as error:
        raise InputError(f"save: part of the simulation cannot be saved ({error}). Wall "
                         "motions and events must be data (a class at module level), "
                         "not lambdas or local functions.") from None
    return out.getvalue()


def _check_saveable(sim, drop_user_events):
    """Refuse, with the fix, what a restart file cannot hold: a user's own event, a wall
    moved by a lambda or local function."""
    users = sim.events.users()
    if users and not drop_user_events:
        t, action = users[0]
        raise InputError(
            f"save: the event at t = {t:.6g} s ({action!r}) is your own function, and "
            "restart files hold only granular's own events (granular.events). Save with "
            "drop_user_events=True and re-attach it after loading: "
            "sim = gr.load(path); sim.at(t, action).")
    for k, wall in enumerate(sim.walls.walls):
        motion = wall.velocity_function
        if motion is None:
            continue
        try:
            pickle.dumps(motion)
        except Exception:
            raise InputError(
                f"save: wall {k} ({wall.name!r}) moves by {motion!r}, which cannot be "
                "saved. Give the motion as data: a constant velocity, "
                "granular.walls.lift(speed, dim, start), or an instance of your own class "
                "with __call__(t) defined at module level.") from None


def _write_atomically(path, data):
    """``data`` into ``path`` through a temporary file renamed over it."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.partial")
    try:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    try:                                   # the rename itself, on disk
        fd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError:
        pass


# ---------------------------------------------------------------------- loading
def _read_checked(path):
    """(header, payload) of a restart file, its format, version and checksum checked."""
    if not path.is_file():
        raise InputError(f"load: path={str(path)!r} is not a file.")
    with open(path, "rb") as f:
        data = f.read()
    if not data.startswith(MAGIC):
        raise RestartError(f"load: {str(path)!r} is not a granular restart file (write one "
                           "with sim.save(path)).")
    line, _, payload = data[len(MAGIC):].partition(b"\n")
    try:
        header = json.loads(line)
        fmt, version = header["format"], header["granular"]
    except (ValueError, KeyError, TypeError):
        raise RestartError(f"load: {str(path)!r} is damaged (its header cannot be "
                           "read).") from None
    if fmt != FORMAT or version != _version():
        raise RestartError(
            f"load: {str(path)!r} was written by granular {version} (restart format "
            f"{fmt}); this is granular {_version()} (format {FORMAT}). Finish the run "
            f"with granular {version}, or start it again.")
    if (len(payload) != header.get("bytes")
            or hashlib.sha256(payload).hexdigest() != header.get("sha256")):
        raise RestartError(f"load: {str(path)!r} is damaged or cut short ({len(payload)} "
                           f"of {header.get('bytes')} bytes, checksum mismatch); use an "
                           "earlier copy.")
    return header, payload


def _threads_asked(asked):
    if asked is None:
        return None
    return checked_int("load", "threads", asked, low=1, high=numba.config.NUMBA_NUM_THREADS)


def _version():
    from . import __version__
    return __version__
