"""The optional dependencies of the tools, and the extras of ``granular-dem`` that install
them (``[project.optional-dependencies]`` in pyproject.toml): one place, so the messages
and the package metadata agree (tests/test_extras.py checks it)."""
import importlib

from .._optional import missing_extra

#: module -> (the extra that installs it, the pip requirement it stands for)
EXTRAS = {
    "dask.distributed": ("calibrate", "dask[distributed]"),
    "meshio": ("liggghts", "meshio"),
}


def require(module, needed_by, instead=""):
    """Import ``module`` (one of :data:`EXTRAS`) for ``needed_by`` (what needs it, the
    subject of the message), or raise :class:`~granular.errors.MissingExtraError` naming
    the extra to install.

    ``instead``: a sentence on what works without it, appended to the message.
    """
    try:
        return importlib.import_module(module)
    except ImportError as err:
        extra, requirement = EXTRAS[module]
        raise missing_extra(needed_by, requirement, extra, instead) from err
