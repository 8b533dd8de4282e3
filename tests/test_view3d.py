"""The 3D view of a notebook (granular.viz.view3d): spheres where the balls are, to scale,
coloured by the field asked for; the static figure without the extra."""
import matplotlib
import numpy as np
import pytest

import granular as gr
from granular import _optional
from granular.errors import InputError, MissingExtraError
from granular.viz import view3d

matplotlib.use("Agg")
MODEL = gr.LinearModel(emod=1e6, kratio=1.0, fric=0.35)


def scene_3d():
    scene = gr.Scene(dim=3, gravity=(0.0, 0.0, -9.81))
    scene.add_balls([[0.02, 0.02, 0.02], [0.05, 0.03, 0.03], [0.03, 0.05, 0.06]],
                    radius=[0.005, 0.006, 0.004], density=1600.0,
                    vel=[[0.3, 0.0, 0.4], [0.0, -0.1, 0.0], [0.0, 0.0, 0.0]])
    scene.add_wall(gr.walls.box((0.0, 0.0, 0.0), (0.08, 0.08, 0.08)))
    return scene, gr.Simulation(scene, MODEL)


def test_field_values_are_the_balls_own():
    scene, sim = scene_3d()
    assert np.allclose(view3d.field_values(sim, "speed"), [0.5, 0.1, 0.0], rtol=0, atol=1e-15)
    assert np.array_equal(view3d.field_values(sim, "radius"), [0.005, 0.006, 0.004])
    assert np.array_equal(view3d.field_values(sim.balls, "height"), [0.02, 0.03, 0.06])
    ref = scene.balls.pos - [[0.0, 0.003, 0.004], [0.0, 0.0, 0.0], [0.001, 0.0, 0.0]]
    assert np.allclose(view3d.field_values(sim, "displacement", ref), [0.005, 0.0, 0.001])
    with pytest.raises(InputError, match="needs reference="):
        view3d.field_values(sim, "displacement")
    with pytest.raises(InputError, match="color_by='colour' is not one of"):
        view3d.field_values(sim, "colour")
    with pytest.raises(InputError, match="pass a granular.Simulation"):
        view3d.field_values(scene, "speed")


@pytest.mark.parametrize("rings, segments", [(5, 8), (3, 6)])
def test_the_sphere_mesh_is_closed_and_to_scale(rings, segments):
    pos = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]])
    vertices, triangles = view3d.sphere_mesh(pos, np.array([0.5, 2.0]), rings, segments)
    v = rings * segments + 2
    assert vertices.shape == (2 * v, 3)
    assert triangles.shape == (2 * 2 * segments * rings, 3)       # Euler: F = 2V - 4
    per_ball = vertices.reshape(2, v, 3)
    assert np.allclose(np.linalg.norm(per_ball - pos[:, None], axis=2), [[0.5], [2.0]])
    assert np.allclose(per_ball.mean(axis=1), pos, atol=1e-12)
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]],
                                    triangles[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2), "every edge joins two triangles: a closed surface"


def test_the_static_figure_needs_no_extra(monkeypatch):
    real = _optional.importlib.import_module

    def hidden(name, *a):
        if name.split(".")[0] in ("plotly", "anywidget"):
            raise ImportError("hidden by the test")
        return real(name, *a)
    monkeypatch.setattr(_optional.importlib, "import_module", hidden)
    _, sim = scene_3d()
    with pytest.raises(MissingExtraError, match=r"pip install 'granular-dem\[view\]'.*static3d"):
        view3d.show3d(sim)
    ax = view3d.static3d(sim, color_by="radius")
    far_to_near = [2, 1, 0]                                        # y = 0.05, 0.03, 0.02
    assert np.array_equal(ax.collections[0].get_array(), sim.balls.radius[far_to_near])
    assert ax.figure.axes[-1].get_ylabel() == "radius [m]"        # the colour bar
    drawn = [line.get_xydata() for line in ax.lines]
    assert len(drawn) == 6           # floor and x walls edge-on, not the y walls' triangles
    assert all(np.ptp(xy[:, 0]) == 0 or np.ptp(xy[:, 1]) == 0 for xy in drawn)


def test_the_view_holds_the_balls_and_the_walls():
    pytest.importorskip("plotly")
    pytest.importorskip("anywidget")
    scene, sim = scene_3d()
    fig = view3d.show3d(sim, color_by="speed", reference=scene.balls.pos)
    assert type(fig).__name__ == "FigureWidget"
    balls, walls = fig.data
    xyz = np.stack([balls.x, balls.y, balls.z], axis=1).reshape(3, 42, 3)
    assert np.allclose(xyz.mean(axis=1), sim.balls.pos, rtol=0, atol=1e-15)
    assert np.allclose(np.linalg.norm(xyz - sim.balls.pos[:, None], axis=2),
                       sim.balls.radius[:, None], rtol=1e-12)
    assert np.allclose(np.asarray(balls.intensity).reshape(3, 42), [[0.5], [0.1], [0.0]])
    corners = sim.walls.facets[sim.walls.facet_on].reshape(-1, 3)
    assert np.array_equal(np.stack([walls.x, walls.y, walls.z], axis=1), corners)
    menu = fig.layout.updatemenus[0]
    assert [b.label for b in menu.buttons] == ["speed", "displacement", "radius", "height"]
    assert menu.active == 0
    radius = np.asarray(menu.buttons[2].args[0]["intensity"][0]).reshape(3, 42)
    assert np.array_equal(radius, np.repeat(sim.balls.radius[:, None], 42, axis=1))


def test_a_2d_scene_lies_in_the_plane_seen_from_above():
    go = pytest.importorskip("plotly.graph_objects")
    scene = gr.Scene(dim=2)
    scene.add_balls([[0.2, 0.1], [0.4, 0.1]], radius=[0.01, 0.02], density=1600.0)
    scene.add_wall(gr.walls.box((0.0, 0.0), (1.0, 1.0)))
    sim = gr.Simulation(scene, MODEL)
    fig = view3d.show3d(sim, color_by="radius", widget=False, menu=())
    assert isinstance(fig, go.Figure) and not fig.layout.updatemenus
    balls, walls = fig.data
    xyz = np.stack([balls.x, balls.y, balls.z], axis=1).reshape(2, 42, 3)
    assert np.allclose(xyz.mean(axis=1), [[0.2, 0.1, 0.0], [0.4, 0.1, 0.0]], atol=1e-15)
    lines = np.stack([walls.x, walls.y, walls.z], axis=1).reshape(3, 3, 3)   # 3 segments
    assert np.array_equal(lines[:, :2, :2], sim.walls.facets)
    assert np.all(np.isnan(lines[:, 2]))
    assert fig.layout.scene.camera.eye.z == 2.0
