"""ParaView output (granular.io): what is written reads back, value for value."""
import pathlib
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import granular as gr
from granular import _optional
from granular import io as gio
from granular.errors import InputError, MissingExtraError

meshio = pytest.importorskip("meshio")

try:                                  # Python >= 3.11
    import tomllib
except ImportError:                   # pragma: no cover
    tomllib = None

ROOT = pathlib.Path(__file__).resolve().parent.parent
MODEL = gr.LinearModel(emod=1e6, kratio=1.0, fric=0.35)


def box_2d():
    """Four discs moving and spinning in a unit box."""
    scene = gr.Scene(dim=2, gravity=(0.0, -9.81))
    scene.add_balls([[0.2, 0.1], [0.4, 0.1], [0.6, 0.2], [0.8, 0.45]],
                    radius=[0.01, 0.012, 0.014, 0.01], density=1600.0,
                    vel=[[1.0, 0.0], [0.0, 0.5], [-0.3, 0.2], [0.0, 3.0]],
                    omega=[1.0, -2.0, 3.0, 0.0])
    scene.add_wall(gr.walls.box((0.0, 0.0), (1.0, 1.0)))
    scene.add_wall(gr.Wall([[[0.5, 0.0], [0.5, 0.3]], [[0.5, 0.3], [0.7, 0.3]]]))
    return scene, gr.Simulation(scene, MODEL)


def box_3d():
    """Two spheres and a two-pebble clump in a box."""
    scene = gr.Scene(dim=3, gravity=(0.0, 0.0, -9.81))
    scene.add_balls([[0.02, 0.02, 0.02], [0.05, 0.02, 0.03]], radius=[0.005, 0.006],
                    density=1600.0, vel=[[0.1, 0.0, 0.2], [0.0, -0.1, 0.0]],
                    omega=[[1.0, 2.0, 3.0], [0.0, 0.0, -1.0]])
    scene.add_clump([[0.03, 0.05, 0.03], [0.04, 0.05, 0.03]], [0.006, 0.005], 2500.0,
                    vel=[0.0, 0.0, -0.1], omega=[0.0, 2.0, 0.0])
    scene.add_wall(gr.walls.box((0.0, 0.0, 0.0), (0.08, 0.08, 0.08)))
    return scene, gr.Simulation(scene, MODEL)


def xyz(a):
    a = np.asarray(a).reshape(len(a), -1)
    return np.hstack([a, np.zeros((len(a), 3 - a.shape[1]))])


def check_balls(path, sim, displacement, ids):
    mesh = meshio.read(path)
    b = sim.balls
    assert np.array_equal(mesh.points, xyz(b.pos))
    assert mesh.cells[0].type == "vertex"
    assert np.array_equal(mesh.cells[0].data.ravel(), np.arange(len(b)))
    d = mesh.point_data
    assert np.array_equal(d["radius"], b.radius)
    assert np.array_equal(d["velocity"], xyz(b.vel))
    spin = np.zeros((len(b), 3))
    if sim.dim == 2:
        spin[:, 2] = b.omega
    else:
        spin[:] = b.omega
    assert np.array_equal(d["spin"], spin)
    assert np.array_equal(d["displacement"], xyz(displacement))
    assert np.array_equal(d["id"], ids)
    return d


def check_walls(path, sim):
    mesh = meshio.read(path)
    on = sim.walls.facet_on
    corners = sim.walls.facets[on].reshape(-1, sim.dim)
    assert np.array_equal(mesh.points, xyz(corners))
    kind = "line" if sim.dim == 2 else "triangle"
    assert mesh.cells[0].type == kind
    cells = mesh.cells[0].data
    assert np.array_equal(mesh.points[cells], xyz(corners).reshape(-1, sim.dim, 3))
    assert np.array_equal(mesh.cell_data["wall"][0], sim.walls.facet_wall[on])
    return mesh


def test_2d_balls_and_walls_read_back_exactly(tmp_path):
    scene, sim = box_2d()
    sim.run(steps=50)
    sim.remove_wall(1)                        # walls gone are not written
    files = gio.write_vtk(sim, tmp_path / "box", reference=scene.balls.pos)
    assert files == (tmp_path / "box_balls.vtu", tmp_path / "box_walls.vtu")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["box_balls.vtu", "box_walls.vtu"]
    d = check_balls(files.balls, sim, sim.balls.pos - scene.balls.pos, np.arange(4))
    assert np.array_equal(d["body"], [-1] * 4)
    assert np.abs(d["displacement"]).max() > 0       # the discs moved
    mesh = check_walls(files.walls, sim)
    assert len(mesh.cells[0].data) == 3                    # the box's floor and sides


def test_3d_clump_body_ids_and_triangles(tmp_path):
    scene, sim = box_3d()
    sim.run(steps=20)
    files = gio.write_vtk(sim, str(tmp_path / "box.vtu"), reference=scene.balls.pos)
    d = check_balls(files.balls, sim, sim.balls.pos - scene.balls.pos, np.arange(4))
    assert np.array_equal(d["body"], [-1, -1, 0, 0])
    check_walls(files.walls, sim)
    assert len(meshio.read(files.walls).cells[0].data) == 10       # an open box: 5 x 2 triangles


def test_without_reference_the_displacement_is_zero(tmp_path):
    _, sim = box_3d()
    sim.run(steps=5)
    files = gio.write_vtk(sim, tmp_path / "now")
    check_balls(files.balls, sim, np.zeros((4, 3)), np.arange(4))


def test_balls_that_left_keep_their_first_id(tmp_path):
    scene = gr.Scene(dim=2, gravity=(0.0, -9.81), domain=((-0.1, -0.1), (1.1, 0.5)))
    scene.add_balls([[0.2, 0.1], [0.4, 0.3], [0.6, 0.3], [0.8, 0.1]], radius=0.01,
                    density=1600.0, vel=[[0.0, 0.0], [0.0, 30.0], [0.0, 5.0], [0.0, 0.0]])
    scene.add_wall(gr.walls.box((0.0, 0.0), (1.0, 1.0)))
    sim = gr.Simulation(scene, MODEL, on_exit="remove")
    with pytest.warns(UserWarning, match="removed 1 balls"):
        sim.run(time=0.1)                     # disc 1 leaves through the top, then disc 2
    assert [out.tolist() for _, out in sim.removed] == [[1], [1]]
    files = gio.write_vtk(sim, tmp_path / "left", reference=scene.balls.pos)
    check_balls(files.balls, sim, sim.balls.pos - scene.balls.pos[[0, 3]], [0, 3])


def pvd_rows(path):
    root = ET.parse(path).getroot()
    assert root.get("type") == "Collection"
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


def test_a_series_lists_its_frames_with_their_times(tmp_path):
    scene, sim = box_3d()
    series = gio.VtkSeries(tmp_path / "run", every_s=2e-4, name="f")
    assert series.interval_s == 2e-4
    times = []
    series(sim)                                        # the watcher's protocol
    times.append(sim.time)
    n = sim.run(steps=100, callback=series.callback(), every=3)
    assert n == 100
    times += [t for t, _ in series.frames[1:]]
    assert np.all(np.diff(times) >= 2e-4 * (1 - 1e-9))
    assert np.all(np.diff(times) < 2e-4 + 3 * sim.dt + 1e-12)
    assert series.frames[-1][0] < sim.time              # the last step is not yet written
    pvd = series.finish(sim)
    times.append(sim.time)
    assert pvd == (tmp_path / "run" / "f_balls.pvd", tmp_path / "run" / "f_walls.pvd")
    assert series.finish(sim) == pvd and len(series.frames) == len(times)   # not twice
    for part, path in zip(("balls", "walls"), pvd):
        rows = pvd_rows(path)
        assert [t for t, _ in rows] == times
        assert [f for _, f in rows] == [f"f_{k:05d}_{part}.vtu" for k in range(len(times))]
        assert all((path.parent / f).is_file() for _, f in rows)
    check_balls(tmp_path / "run" / pvd_rows(pvd.balls)[-1][1], sim,
                sim.balls.pos - scene.balls.pos, np.arange(4))   # from the first frame
    assert not list((tmp_path / "run").glob("*.part"))


def test_the_collection_is_whole_after_each_frame(tmp_path):
    _, sim = box_2d()
    series = gio.VtkSeries(tmp_path, every_s=0.01)
    for k in range(3):
        series(sim)
        assert len(pvd_rows(series.pvd.balls)) == k + 1
        sim.run(steps=10)


@pytest.mark.parametrize("path, match", [
    ("nowhere/x", "does not exist"), ("x.vtk", "ends in '.vtk'"), (3, "file path")])
def test_bad_paths_are_refused_before_writing(tmp_path, monkeypatch, path, match):
    monkeypatch.chdir(tmp_path)
    _, sim = box_2d()
    with pytest.raises(InputError, match=match):
        gio.write_vtk(sim, path)
    assert not list(tmp_path.iterdir())


def test_bad_inputs_are_refused(tmp_path):
    scene, sim = box_2d()
    with pytest.raises(InputError, match="not a granular.Simulation"):
        gio.write_vtk(scene, tmp_path / "x")
    with pytest.raises(InputError, match=r"shape \(4, 3\) must be \(n, 2\)"):
        gio.write_vtk(sim, tmp_path / "x", reference=np.zeros((4, 3)))
    with pytest.raises(InputError, match="every_s=0.0 must be > 0"):
        gio.VtkSeries(tmp_path, every_s=0)
    with pytest.raises(InputError, match="every_s"):
        gio.VtkSeries(tmp_path, every_s=float("nan"))
    with pytest.raises(InputError, match="plain file prefix"):
        gio.VtkSeries(tmp_path, name="../up")
    (tmp_path / "file").write_text("")
    with pytest.raises(InputError, match="is a file"):
        gio.VtkSeries(tmp_path / "file")
    with pytest.raises(InputError, match="not a granular.Simulation"):
        gio.VtkSeries(tmp_path / "s")(scene)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "s"]


def test_without_meshio_the_vtk_extra_is_named(tmp_path, monkeypatch):
    real = _optional.importlib.import_module

    def hidden(name, *a):
        if name == "meshio":
            raise ImportError("hidden by the test")
        return real(name, *a)
    monkeypatch.setattr(_optional.importlib, "import_module", hidden)
    _, sim = box_2d()
    with pytest.raises(MissingExtraError, match=r"pip install 'granular-dem\[vtk\]'"):
        gio.write_vtk(sim, tmp_path / "x")
    with pytest.raises(MissingExtraError, match=r"granular-dem\[vtk\]"):
        gio.VtkSeries(tmp_path / "s")
    assert not list(tmp_path.iterdir())


@pytest.mark.skipif(tomllib is None, reason="tomllib needs Python 3.11")
def test_the_extras_are_in_pyproject():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"]
    for extra, modules in _optional.EXTRAS.items():
        for name in modules:
            for where in (extra, "test", "lessons"):      # lesson 17 uses both
                assert any(r.startswith(name) for r in extras[where]), (where, name)
