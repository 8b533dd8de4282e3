"""3D in a notebook: balls as spheres to scale in an interactive plotly view (rotate, zoom,
a menu to colour by a field), and the static matplotlib figure to show beside it.

:func:`show3d` needs the extra ``view`` (plotly and anywidget: ``pip install
'granular-dem[view]'``), and returns a plotly ``FigureWidget``, which JupyterLab and
Notebook 7 draw with ipywidgets 8. :func:`static3d` needs nothing more than matplotlib
(an x-z section, :func:`~granular.viz.balls.plot_balls`): a page or a PDF shows it where
the widget cannot be drawn. Both colour by the same fields (:data:`FIELDS`).
"""
import numpy as np

from .._optional import require_extra
from ..cycle import Simulation
from ..errors import InputError
from ..io import ball_fields, wall_mesh
from ..scene import Balls
from .balls import plot_balls

__all__ = ["show3d", "static3d", "field_values", "FIELDS", "sphere_mesh"]

#: field -> its label; the values are :func:`field_values`.
FIELDS = {"speed": "speed [m/s]", "displacement": "displacement [m]", "radius": "radius [m]",
          "height": "height [m]", "spin": "spin [rad/s]", "body": "clump (-1: free ball)",
          "id": "ball id"}
#: the menu of :func:`show3d` by default (displacement only where a reference is given)
MENU = ("speed", "displacement", "radius", "height")


def _balls(obj):
    if isinstance(obj, Simulation):
        return obj.balls
    if isinstance(obj, Balls):
        return obj
    raise InputError(f"view3d: got {type(obj).__name__}; pass a granular.Simulation or "
                     "its balls (sim.balls, scene.balls).")


def field_values(obj, color_by="speed", reference=None):
    """The scalar ``color_by`` (one of :data:`FIELDS`) of each ball of ``obj`` (a
    Simulation or Balls), (n,): the magnitude of a vector field, the last coordinate for
    ``height``. ``displacement`` needs ``reference``, the positions at the start (see
    :func:`granular.io.ball_fields`)."""
    balls = _balls(obj)
    if color_by not in FIELDS:
        raise InputError(f"view3d: color_by={color_by!r} is not one of {sorted(FIELDS)}.")
    if color_by == "displacement" and reference is None:
        raise InputError("view3d: color_by='displacement' needs reference=, the balls' "
                         "positions at the start (e.g. scene.balls.pos).")
    if color_by == "height":
        return balls.pos[:, -1].copy()
    f = ball_fields(obj, reference)
    key = {"speed": "velocity"}.get(color_by, color_by)
    value = f[key]
    return np.linalg.norm(value, axis=1) if value.ndim == 2 else value.astype(float)


def static3d(obj, color_by="speed", reference=None, ax=None, cmap="viridis"):
    """The balls of ``obj`` as :func:`~granular.viz.balls.plot_balls` draws them, coloured
    by ``color_by`` as in :func:`show3d`, with the walls still in the scene; returns the
    axis. 3D: seen along y, far to near (the front row, smallest y, on top), with the
    walls seen edge-on (those whose facets contain the y direction)."""
    balls = _balls(obj)
    values = field_values(obj, color_by, reference)
    order = np.argsort(-balls.pos[:, 1], kind="stable") if balls.dim == 3 else \
        np.arange(len(balls))
    walls = ()
    if isinstance(obj, Simulation):
        facets = obj.walls.facets[obj.walls.facet_on]
        if balls.dim == 3:
            normal = np.cross(facets[:, 1] - facets[:, 0], facets[:, 2] - facets[:, 0])
            facets = facets[np.abs(normal[:, 1]) <= 1e-9 * np.linalg.norm(normal, axis=1)]
        walls = [facets]
    return plot_balls(balls.pos[order], balls.radius[order], color=values[order], ax=ax,
                      cmap=cmap, walls=walls, label=FIELDS[color_by])


def sphere_mesh(pos, radius, rings=5, segments=8):
    """Every ball as a polygon sphere: ``(vertices (n*v, 3), triangles (n*f, 3))``, ball
    i's vertices being rows ``i*v ... i*v + v - 1`` (v = rings*segments + 2), all at
    distance ``radius[i]`` from its centre (z = 0 in 2D)."""
    theta = np.pi * np.arange(1, rings + 1) / (rings + 1)
    phi = 2 * np.pi * np.arange(segments) / segments
    ring = np.stack([np.outer(np.sin(theta), np.cos(phi)), np.outer(np.sin(theta), np.sin(phi)),
                     np.outer(np.cos(theta), np.ones(segments))], axis=-1).reshape(-1, 3)
    unit = np.vstack([[0.0, 0.0, 1.0], ring, [0.0, 0.0, -1.0]])
    k = np.arange(segments)
    nxt = (k + 1) % segments
    faces = [np.stack([np.zeros(segments, int), 1 + k, 1 + nxt], 1)]          # top cap
    for r in range(rings - 1):
        a, b = 1 + r * segments, 1 + (r + 1) * segments
        faces += [np.stack([a + k, b + k, b + nxt], 1), np.stack([a + k, b + nxt, a + nxt], 1)]
    last = len(unit) - 1
    a = 1 + (rings - 1) * segments
    faces.append(np.stack([a + k, np.full(segments, last), a + nxt], 1))       # bottom cap
    faces = np.vstack(faces)
    pos = np.asarray(pos, dtype=float)
    centre = np.zeros((len(pos), 3))
    centre[:, :pos.shape[1]] = pos
    vertices = centre[:, None, :] + np.asarray(radius)[:, None, None] * unit[None]
    triangles = faces[None] + len(unit) * np.arange(len(pos))[:, None, None]
    return vertices.reshape(-1, 3), triangles.reshape(-1, 3)


def _ball_trace(go, balls, values, label, cmap, rings, segments):
    vertices, triangles = sphere_mesh(balls.pos, balls.radius, rings, segments)
    per_ball = len(vertices) // max(len(balls), 1)
    return go.Mesh3d(x=vertices[:, 0], y=vertices[:, 1], z=vertices[:, 2],
                     i=triangles[:, 0], j=triangles[:, 1], k=triangles[:, 2],
                     intensity=np.repeat(values, per_ball), colorscale=cmap,
                     colorbar=dict(title=dict(text=label)), name="balls", flatshading=False,
                     hovertemplate=f"{label}: %{{intensity:.3g}}<extra></extra>")


def _wall_trace(go, sim):
    """The walls still in the scene: see-through triangles (3D) or lines at z = 0 (2D)."""
    points, cells, _ = wall_mesh(sim)
    if sim.dim == 3:
        return go.Mesh3d(x=points[:, 0], y=points[:, 1], z=points[:, 2], i=cells[:, 0],
                         j=cells[:, 1], k=cells[:, 2], color="lightsteelblue", opacity=0.2,
                         name="walls", hoverinfo="skip")
    ends = np.full((len(cells), 3, 3), np.nan)
    ends[:, :2] = points[cells]                    # NaN rows break the line between facets
    ends = ends.reshape(-1, 3)
    return go.Scatter3d(x=ends[:, 0], y=ends[:, 1], z=ends[:, 2], mode="lines",
                        line=dict(color="black", width=3), name="walls", hoverinfo="skip")


def _menu(obj, reference, fields, per_ball, color_by):
    """Buttons that recolour the balls (trace 0) in the browser, without a kernel."""
    names = [n for n in fields if n != "displacement" or reference is not None]
    buttons = [dict(label=name, method="restyle",
                    args=[{"intensity": [np.repeat(field_values(obj, name, reference),
                                                   per_ball)],
                           "colorbar.title.text": FIELDS[name]}, [0]]) for name in names]
    return [dict(buttons=buttons, direction="down", x=0.0, y=1.0, xanchor="left",
                 yanchor="top", active=names.index(color_by) if color_by in names else -1)
            ] if len(buttons) > 1 else []


def show3d(obj, color_by="speed", reference=None, menu=MENU, walls=True, cmap="Viridis",
           rings=5, segments=8, widget=True, height=520):
    """An interactive 3D view of the balls of ``obj`` (a Simulation, or Balls) as spheres
    to scale, coloured by ``color_by`` (:data:`FIELDS`): drag to rotate, scroll to zoom,
    the menu (``menu``: fields, () for none) recolours. A 2D scene is drawn in the plane
    z = 0, seen from above. Needs the extra ``view``
    (:class:`~granular.errors.MissingExtraError` otherwise); :func:`static3d` draws the
    same colours with matplotlib.

    Parameters
    ----------
    reference : (n0, dim) array [m], optional
        Positions at the start, for ``displacement`` (:func:`granular.io.ball_fields`).
    walls : bool
        Draw the walls still in the scene (a Simulation's), see-through in 3D.
    rings, segments : int
        The spheres' polygons: ``rings * segments + 2`` vertices a ball (42 by default;
        a browser draws some 10^5 balls so).
    widget : bool
        A ``plotly.graph_objects.FigureWidget`` (default), else a plain ``Figure`` (for
        ``write_html``).
    """
    balls = _balls(obj)
    values = field_values(obj, color_by, reference)
    require_extra("view", "The interactive 3D view (granular.viz.view3d.show3d)",
                  "granular.viz.view3d.static3d draws the static figure without it.")
    import plotly.graph_objects as go
    traces = [_ball_trace(go, balls, values, FIELDS[color_by], cmap, rings, segments)]
    if walls and isinstance(obj, Simulation) and obj.walls.facet_on.any():
        traces.append(_wall_trace(go, obj))
    per_ball = rings * segments + 2
    fig = go.Figure(traces)
    camera = dict(eye=dict(x=0.0, y=0.0, z=2.0), up=dict(x=0, y=1, z=0)) if balls.dim == 2 \
        else dict(up=dict(x=0, y=0, z=1), eye=dict(x=0.5, y=-1.8, z=0.9))   # from the front
    fig.update_layout(scene=dict(aspectmode="data", camera=camera, xaxis_title="x [m]",
                                 yaxis_title="y [m]", zaxis_title="z [m]"),
                      updatemenus=_menu(obj, reference, menu, per_ball, color_by), height=height,
                      margin=dict(l=0, r=0, t=30, b=0), showlegend=False)
    return go.FigureWidget(fig) if widget else fig
