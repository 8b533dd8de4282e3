"""Optional dependencies of the engine's own outputs and of the figures: ParaView files
(:mod:`granular.io`, meshio) and the interactive 3D view (:mod:`granular.viz.view3d`,
plotly). Imported when a function needs them; a missing one is a
:class:`~granular.errors.MissingExtraError` naming the extra of ``granular-dem`` that
installs it (``[project.optional-dependencies]`` in pyproject.toml, checked by
tests/test_io.py)."""
import importlib

from .errors import MissingExtraError

#: what needs it -> (the extra that installs it, the modules it needs, as pip names them)
EXTRAS = {
    "vtk": ("meshio",),
    "view": ("plotly", "anywidget"),
}


def require_extra(extra, needed_by, instead=""):
    """Import every module of ``extra`` (one of :data:`EXTRAS`) for ``needed_by`` (the
    subject of the message) and return them, or raise
    :class:`~granular.errors.MissingExtraError` naming the extra to install.
    ``instead``: what works without it, appended to the message."""
    modules = []
    for name in EXTRAS[extra]:
        try:
            modules.append(importlib.import_module(name))
        except ImportError as err:
            raise missing_extra(needed_by, name, extra, instead) from err
    return modules


def missing_extra(needed_by, requirement, extra, instead=""):
    """The :class:`~granular.errors.MissingExtraError` of ``needed_by`` missing
    ``requirement``, which ``pip install 'granular-dem[extra]'`` installs (the one wording
    of every such message, the tools' too)."""
    return MissingExtraError(
        f"{needed_by} needs {requirement}, which is not installed: pip install "
        f"'granular-dem[{extra}]' (in a clone of the repository: pip install -e "
        f"'.[{extra}]')." + (f" {instead}" if instead else ""))
