"""Optional dependencies: a tool that needs one says which extra installs it, and the
engine and the main job (``granular collapse``) need none."""
import builtins
import importlib
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from granular.errors import GranularError, MissingExtraError
from granular.tools import _extras
from granular.tools.sweep import run_sweep

try:                                  # Python >= 3.11
    import tomllib
except ImportError:                   # pragma: no cover
    tomllib = None

ROOT = pathlib.Path(__file__).resolve().parent.parent


@pytest.fixture
def missing(monkeypatch):
    """``missing("meshio")``: importing that module (or a submodule) fails from now on."""
    def hide(name):
        real_import = builtins.__import__
        real_import_module = importlib.import_module

        def blocked(module):
            return module == name or module.startswith(name + ".")

        def fake_import(module, *args, **kw):
            if blocked(module):
                raise ImportError(f"No module named {module!r} (hidden by the test)")
            return real_import(module, *args, **kw)

        def fake_import_module(module, *args, **kw):
            if blocked(module):
                raise ImportError(f"No module named {module!r} (hidden by the test)")
            return real_import_module(module, *args, **kw)

        monkeypatch.setattr(builtins, "__import__", fake_import)
        monkeypatch.setattr(importlib, "import_module", fake_import_module)
    return hide


def _square(x):
    return x * x


def test_a_sweep_on_dask_without_dask_names_the_calibrate_extra(missing):
    missing("dask")
    with pytest.raises(MissingExtraError, match=r"pip install 'granular-dem\[calibrate\]'") \
            as err:
        run_sweep(_square, [1, 2, 3], workers=1)
    assert isinstance(err.value, ImportError) and isinstance(err.value, GranularError)
    assert "scheduler='serial'" in str(err.value)
    assert run_sweep(_square, [1, 2, 3], scheduler="serial") == [1, 4, 9]  # needs no Dask


def test_the_calibrate_command_without_dask_says_so_in_one_line(missing, capsys):
    from granular import cli
    missing("dask")
    assert cli.main(["calibrate", "--rr-fric", "0.5", "--restitution", "0.2"]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert err.startswith("granular calibrate: ") and "granular-dem[calibrate]" in err


def test_a_liggghts_deck_without_meshio_names_the_liggghts_extra(missing, tmp_path):
    import granular as gr
    from granular.tools import liggghts
    missing("meshio")
    scene = gr.Scene(dim=3)
    scene.add_balls([[0.02, 0.02, 0.02]], radius=0.0045, density=1600.0)
    scene.add_wall(gr.walls.box((0, 0, 0), (0.04, 0.04, 0.06)))
    model = gr.LinearModel(emod=1e6, kratio=1.0, fric=0.35)
    with pytest.raises(MissingExtraError, match=r"pip install 'granular-dem\[liggghts\]'"):
        liggghts.write_deck(scene, model, tmp_path, steps=10)
    assert not list(tmp_path.iterdir()), "nothing is written before the check"
    with pytest.raises(MissingExtraError, match=r"granular-dem\[liggghts\]"):
        liggghts.write_stl(tmp_path / "w.stl", np.zeros((1, 3, 3)))
    with pytest.raises(MissingExtraError, match=r"granular-dem\[liggghts\]"):
        liggghts.collapse_deck(tmp_path, case=1, scale=3.0)   # refused before packing


@pytest.mark.skipif(tomllib is None, reason="tomllib needs Python 3.11")
def test_the_extras_named_in_the_messages_are_in_pyproject():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = meta["optional-dependencies"]
    core = " ".join(meta["dependencies"])
    for module, (extra, requirement) in _extras.EXTRAS.items():
        assert extra in extras, f"pyproject.toml has no extra [{extra}] for {module}"
        assert any(r.startswith(requirement) for r in extras[extra]), (extra, requirement)
        assert any(r.startswith(requirement) for r in extras["test"]), \
            f"the test extra (what CI installs) lacks {requirement}"
        assert requirement.split("[")[0] not in core, \
            f"{requirement} is a tool's dependency: an extra, not a core one"


#: Run in a fresh interpreter where dask, distributed and meshio cannot be imported.
_WITHOUT_EXTRAS = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("dask", "distributed", "meshio"):
            raise ImportError(f"{name} hidden by the test")
sys.meta_path.insert(0, Block())
"""


def test_the_main_job_runs_without_any_extra(tmp_path):
    """README's main job, ``pip install -e . && granular collapse``: no extra needed (a
    small, short collapse here), and neither the engine nor the command imports one."""
    code = _WITHOUT_EXTRAS + (
        "import granular, granular.viz, granular.measure\n"
        "from granular import cli\n"
        "assert cli.main(['collapse', '--scale', '3', '--max-time', '0.05', '--quiet']) == 0\n"
        "assert cli.main(['demo', '--n', '50', '--time', '0.01', '--plot', '', '--quiet']) == 0\n"
        "assert not [m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed', "
        "'meshio')]\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, check=True,
                         capture_output=True, text=True).stdout
    assert "granular collapse: case 1" in out and (tmp_path / "collapse.png").exists()
