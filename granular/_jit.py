"""The one place numba options live.

Every compiled kernel in granular is made with :func:`njit` (serial) or :func:`pjit`
(``parallel=True``, loops written with :data:`prange`). Both cache to disk
(``cache=True``), use numpy's error model (no Python exceptions inside kernels, so loops
vectorise), and never ``fastmath`` (it makes ``np.isnan`` blind to NaNs).

numba's cache checks only the file of the function it compiled, so a kernel that inlines
a law from another module would keep the old law after an edit. The cache therefore lives
in a folder named after a hash of granular's compiled modules: any edit to them starts a
fresh cache.
It sits under ``$NUMBA_CACHE_DIR`` if set, else ``~/.cache/granular``.

Set ``NUMBA_DISABLE_JIT=1`` to run every kernel as plain Python (coverage runs).

Parallel kernels prefer numba's OpenMP threading layer to TBB (unless
``NUMBA_THREADING_LAYER`` says otherwise): on the 3D collapse it ran the cycle 7 % faster
at 2 threads, and TBB's pool (present wherever Debian's libtbb12 is, which LIGGGHTS
pulls in) could spin for minutes in its finaliser when the process exits.
"""
import functools
import hashlib
import os
import pathlib

import numba


def _source_hash():
    """Hash of the modules that hold compiled code (those importing this one)."""
    digest = hashlib.sha1()
    root = pathlib.Path(__file__).parent
    for path in sorted(root.rglob("*.py")):
        text = path.read_bytes()
        if path.name == "_jit.py" or b"_jit import" in text:
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(text)
    return digest.hexdigest()[:12]


def _cache_dir():
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.path.expanduser("~"), ".cache", "granular")
    return os.path.join(base, "numba-" + _source_hash())


CACHE_DIR = _cache_dir()
numba.config.CACHE_DIR = CACHE_DIR
if not os.environ.get("NUMBA_THREADING_LAYER"):
    numba.config.THREADING_LAYER_PRIORITY = ["omp", "tbb", "workqueue"]

njit = functools.partial(numba.njit, cache=True, error_model="numpy")
pjit = functools.partial(numba.njit, cache=True, error_model="numpy", parallel=True)
#: A parallel kernel kept out of the on-disk cache: one compiled for a contact law defined
#: outside granular. numba's cache index lists every signature of a kernel, and reading it
#: unpickles them all, so a law from a user's script in the index would make every later
#: process that cannot import that script fail to load the kernel.
pjit_uncached = functools.partial(numba.njit, cache=False, error_model="numpy",
                                  parallel=True)
#: Small helpers and the contact laws called from kernels: marked for LLVM to inline
#: (``forceinline``). Left to LLVM's own judgement the large laws stayed calls, which cost
#: 10 % of the contact kernel; numba's IR-level ``inline='always'`` tripled compile times.
inline = functools.partial(numba.njit, cache=True, error_model="numpy", forceinline=True)
#: An inline helper that takes any law's record (the per-contact sequence): kept out of
#: the on-disk cache for the reason of :data:`pjit_uncached`. It costs nothing when the
#: kernels load from the cache, which holds them whole.
inline_any_law = functools.partial(numba.njit, cache=False, error_model="numpy",
                                   forceinline=True)
prange = numba.prange

#: id(kernel) -> (factory, args, kwargs, index): how each kernel a :func:`kernel_factory`
#: made can be made again (a restart file, :mod:`granular.restart`, names kernels by it).
RECIPES = {}


def kernel_factory(factory):
    """A factory of compiled kernels (one, or a tuple of them) for a dimension and feature
    set: each set is compiled once (cached), and every kernel made is recorded in
    :data:`RECIPES`, so that state holding it can be saved without its machine code."""
    cached = functools.lru_cache(maxsize=None)(factory)

    @functools.wraps(factory)
    def make(*args, **kwargs):
        made = cached(*args, **kwargs)
        many = isinstance(made, tuple)
        for index, kernel in enumerate(made if many else (made,)):
            RECIPES.setdefault(id(kernel), (make, args, kwargs, index if many else None))
        return made
    return make


def remake(factory, args, kwargs, index):
    """The kernel of a :data:`RECIPES` entry, made (or fetched) again."""
    made = factory(*args, **kwargs)
    return made if index is None else made[index]


__all__ = ["njit", "pjit", "pjit_uncached", "inline", "inline_any_law", "prange",
           "kernel_factory", "remake", "RECIPES", "CACHE_DIR"]
