"""Input validation: every bad input raises InputError (a ValueError) in Python, before any
kernel runs, with a message that names the offending field and says what to do."""
import math
import warnings

import numpy as np
import pytest

import granular as gr
from granular import InputError

R = 0.01


def model(**kw):
    kw.setdefault("emod", 1e6)
    kw.setdefault("fric", 0.35)
    return gr.LinearModel(**kw)


def one_ball_scene(dim, **kw):
    scene = gr.Scene(dim=dim, gravity=(0.0,) * dim, **kw)
    x = np.full(dim, 0.5)
    scene.add_balls(x[None, :], R, density=1000.0)
    return scene


def raises(match, *words):
    """pytest.raises(InputError) whose message matches ``match`` and contains ``words``."""
    return _Raises(match, words)


class _Raises:
    def __init__(self, match, words):
        self.ctx = pytest.raises(InputError, match="(?i)" + match)
        self.words = words

    def __enter__(self):
        self.info = self.ctx.__enter__()
        return self.info

    def __exit__(self, *exc):
        out = self.ctx.__exit__(*exc)       # raises on no exception or a non-match
        if not out:                         # another exception type: let it propagate
            return out
        msg = str(self.info.value).lower()
        for w in self.words:
            assert w.lower() in msg, f"message {msg!r} does not mention {w!r}"
        return out


def test_input_error_is_a_value_error():
    assert issubclass(InputError, ValueError)
    assert issubclass(InputError, gr.GranularError)


# ----------------------------------------------------------------------------- balls
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("field", ["radius", "density"])
@pytest.mark.parametrize("value", [0.0, -1.0, [0.01, -0.01]])
def test_nonpositive_radius_or_density(dim, field, value):
    scene = gr.Scene(dim=dim)
    kw = {"radius": R, "density": 1000.0}
    kw[field] = value
    with raises(field, "> 0", "positive"):
        scene.add_balls(np.array([[0.0] * dim, [1.0] * dim]), **kw)
    assert len(scene.balls) == 0          # nothing half-added


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("field", ["radius", "density"])
@pytest.mark.parametrize("value", [math.nan, math.inf])
def test_nonfinite_radius_or_density(dim, field, value):
    kw = {"radius": R, "density": 1000.0, field: value}
    with raises(field, "nan or inf", "finite"):
        gr.Scene(dim=dim).add_balls(np.zeros((1, dim)), **kw)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("field", ["pos", "vel"])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_nonfinite_position_or_velocity(dim, field, value):
    arrays = {"pos": np.zeros((3, dim)), "vel": np.zeros((3, dim))}
    arrays["pos"][:, 0] = [0.0, 0.1, 0.2]
    arrays[field][1, -1] = value
    with raises(field, "nan or inf", "finite", "[1]"):
        gr.Scene(dim=dim).add_balls(arrays["pos"], R, vel=arrays["vel"])


@pytest.mark.parametrize("dim", [2, 3])
def test_nonfinite_omega(dim):
    omega = np.zeros(2 if dim == 2 else (2, 3))
    omega[1] = math.nan
    with raises("omega", "nan or inf"):
        gr.Scene(dim=dim).add_balls([[0.0] * dim, [0.1] * dim], R, omega=omega)


@pytest.mark.parametrize("dim,shape", [(2, (4, 3)), (3, (4, 2)), (2, (4,)), (3, (4, 3, 1)),
                                       (3, (2,))])
def test_wrong_position_shape(dim, shape):
    with raises("pos", f"(n, {dim})", str(shape)):
        gr.Scene(dim=dim).add_balls(np.zeros(shape), R)


@pytest.mark.parametrize("dim", [2, 3])
def test_empty_positions(dim):
    with raises("pos", "empty", "at least one"):
        gr.Scene(dim=dim).add_balls(np.zeros((0, dim)), R)


@pytest.mark.parametrize("dim,field,shape", [(2, "vel", (4, 3)), (3, "vel", (4, 2)),
                                             (2, "vel", (3, 2)), (2, "omega", (4, 3)),
                                             (3, "omega", (4,)), (3, "omega", (4, 1)),
                                             (2, "omega", (3,))])
def test_wrong_vector_shapes(dim, field, shape):
    pos = np.zeros((4, dim))
    pos[:, 0] = np.arange(4) * 0.1
    with raises(field, "shape", str(shape)):
        gr.Scene(dim=dim).add_balls(pos, R, **{field: np.zeros(shape)})


@pytest.mark.parametrize("field", ["radius", "density"])
def test_wrong_per_ball_shape(field):
    kw = {"radius": R, "density": 1000.0, field: np.full(3, 1.0)}
    with raises(field, "shape", "(2,)"):
        gr.Scene(dim=2).add_balls(np.zeros((2, 2)), **kw)


def test_wrong_fixed_shape():
    """``fixed`` with one flag too few is an InputError naming ``fixed``, not numpy's
    broadcasting ValueError."""
    with raises("fixed", "shape"):
        gr.Scene(dim=2).add_balls(np.zeros((3, 2)), R, fixed=[True, False])


# ----------------------------------------------------------------------------- scene
@pytest.mark.parametrize("dim", [1, 4, "3"])
def test_bad_dimension(dim):
    with raises("dim", "2", "3"):
        gr.Scene(dim=dim)


@pytest.mark.parametrize("dim,gravity", [(2, (0.0, 0.0, -9.81)), (3, (0.0, -9.81)),
                                         (2, (0.0, math.nan))])
def test_bad_gravity(dim, gravity):
    with raises("gravity", f"{dim}"):
        gr.Scene(dim=dim, gravity=gravity)


@pytest.mark.parametrize("domain", [((0.0, 0.0), (1.0, 0.0)), ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0)),
                                    ((1.0, 1.0), (0.0, 0.0))])
def test_bad_domain(domain):
    with raises("domain", "hi > lo"):
        gr.Scene(dim=2, domain=domain)


@pytest.mark.parametrize("dim", [2, 3])
def test_ball_outside_domain_at_start(dim):
    scene = gr.Scene(dim=dim, domain=(np.zeros(dim), np.ones(dim)))
    x = np.full((2, dim), 0.5)
    x[1, 0] = 1.5
    scene.add_balls(x, R)
    with raises("outside", "domain", "[1]"):
        gr.Simulation(scene, model())


# ----------------------------------------------------------------------------- overlaps
@pytest.mark.parametrize("dim", [2, 3])
def test_balls_at_the_same_position(dim):
    scene = gr.Scene(dim=dim, gravity=(0.0,) * dim)
    scene.add_balls(np.full((2, dim), 0.5), R)
    with raises("overlap", "0 and 1", "apart"):
        gr.Simulation(scene, model())


@pytest.mark.parametrize("dim", [2, 3])
def test_balls_overlapping_beyond_the_initial_limit(dim):
    scene = gr.Scene(dim=dim, gravity=(0.0,) * dim)
    x = np.full((2, dim), 0.5)
    x[1, 0] += 2 * R * 0.85                   # overlap 0.3 R > 0.25 R
    scene.add_balls(x, R)
    with raises("overlap", "max_initial_overlap"):
        gr.Simulation(scene, model())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gr.Simulation(scene, model(), max_initial_overlap=0.35)   # accepted when asked


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("overlap", [0.3, 1.0])
def test_ball_overlapping_a_wall_beyond_the_initial_limit(dim, overlap):
    """A ball created sunk into a wall by more than max_initial_overlap (0.25 R) is an input
    error, like two overlapping balls; not silently accepted (0.3 R) nor a
    StabilityError (1.0 R: 'contacts too soft for these speeds')."""
    scene = gr.Scene(dim=dim)
    x = np.zeros(dim)
    x[-1] = R * (1.0 - overlap)
    scene.add_balls(x[None, :], R)
    floor = [[[-1.0, 0.0], [1.0, 0.0]]] if dim == 2 else \
        [[[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]]]
    scene.add_wall(gr.Wall(floor, name="floor"))
    with raises("overlap", "wall"):
        gr.Simulation(scene, model())


# ----------------------------------------------------------------------------- timestep
@pytest.mark.parametrize("dim", [2, 3])
def test_dt_above_critical(dim):
    scene = one_ball_scene(dim)
    crit = gr.Simulation(scene, model()).dt_critical
    with raises("dt", "critical", "force_dt"):
        gr.Simulation(scene, model(), dt=1.5 * crit)
    sim = gr.Simulation(scene, model(), dt=1.5 * crit, force_dt=True)
    assert sim.dt == 1.5 * crit
    assert gr.Simulation(scene, model(), dt=0.5 * crit).dt == 0.5 * crit


@pytest.mark.parametrize("dt", [0.0, -1e-5, math.nan, math.inf])
def test_dt_not_positive(dt):
    with raises("dt", "positive"):
        gr.Simulation(one_ball_scene(2), model(), dt=dt)


@pytest.mark.parametrize("kw,field", [({"local_damping": 1.0}, "local_damping"),
                                      ({"local_damping": -0.1}, "local_damping"),
                                      ({"safety": 0.0}, "safety"), ({"safety": 1.5}, "safety"),
                                      ({"on_exit": "ignore"}, "on_exit"),
                                      ({"skin": 0.0}, "skin"), ({"skin": -1.0}, "skin")])
def test_bad_simulation_options(kw, field):
    with raises(field):
        gr.Simulation(one_ball_scene(2), model(), **kw)


@pytest.mark.parametrize("field", ["max_overlap", "max_step", "max_initial_overlap"])
@pytest.mark.parametrize("value", [-1.0, math.nan])
def test_bad_limits(field, value):
    """The stability limits must be positive numbers: a negative max_overlap is an input
    error, not a StabilityError at t=0 ('contacts too soft')."""
    with raises(field):
        gr.Simulation(one_ball_scene(2), model(), **{field: value})


def test_bad_scene_and_model_types():
    with raises("scene", "Scene"):
        gr.Simulation("scene", model())
    with raises("model", "LinearModel"):
        gr.Simulation(one_ball_scene(2), {"emod": 1e6})
    with raises("no balls", "add_balls"):
        gr.Simulation(gr.Scene(dim=2), model())


# ----------------------------------------------------------------------------- model
@pytest.mark.parametrize("kw,field,words", [
    ({"emod": -1.0}, "emod", [">", "positive"]),
    ({"emod": 0.0}, "emod", [">", "positive"]),
    ({"emod": math.nan}, "emod", ["finite"]),
    ({"emod": "stiff"}, "emod", ["not a number"]),
    ({"emod": None, "kn": -5.0}, "kn", ["positive"]),
    ({"emod": None, "kn": 1e5, "ks": -1.0}, "ks", [">="]),
    ({"kratio": 0.0}, "kratio", ["positive"]),
    ({"kratio": -2.0}, "kratio", ["positive"]),
    ({"fric": -0.1}, "fric", [">= 0"]),
    ({"fric": math.inf}, "fric", ["finite"]),
    ({"dp_nratio": 1.5}, "dp_nratio", ["< 1", "[0, 1)"]),
    ({"dp_nratio": 1.0}, "dp_nratio", ["< 1", "critical"]),
    ({"dp_sratio": -0.1}, "dp_sratio", [">= 0"]),
    ({"dp_mode": 7}, "dp_mode", ["0, 1, 2 or 3"]),
    ({"dp_mode": 1.5}, "dp_mode", ["0, 1, 2 or 3"]),
    ({"dp_mode": "full"}, "dp_mode", ["0, 1, 2 or 3"]),
])
def test_bad_model_parameters(kw, field, words):
    with raises(field, *words):
        model(**kw)


def test_emod_and_kn_both_or_neither():
    with raises("emod", "kn", "exactly one"):
        gr.LinearModel(emod=1e6, kn=1e5)
    with raises("emod", "kn", "exactly one"):
        gr.LinearModel()


def test_ks_with_emod_is_not_silently_ignored():
    """With emod (the deformability rule) ks = kn / kratio; a direct ks given as well would
    be silently dropped, so it must be refused (or honoured)."""
    try:
        m = gr.LinearModel(emod=1e6, ks=123.0, fric=0.3)
    except InputError as e:
        assert "ks" in str(e) and ("kratio" in str(e) or "kn" in str(e))
        return
    assert m.shear_stiffness(R, R, dim=3) == pytest.approx(123.0), \
        "ks=123 was accepted but the model uses kn/kratio instead"


def test_unknown_model_parameter_is_named():
    with pytest.raises((TypeError, InputError), match="frction"):
        gr.LinearModel(emod=1e6, frction=0.3)


# ----------------------------------------------------------------------------- walls
@pytest.mark.parametrize("facets,words", [
    ([[[0.3, 0.2], [0.3, 0.2]]], ["zero length", "[0]"]),
    ([[[0.0, 0.0], [1.0, 0.0]], [[0.5, 0.5], [0.5, 0.5]]], ["zero length", "[1]"]),
    ([[[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]]], ["zero area", "collinear"]),
    ([[[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]], ["zero area"]),
    ([[[1.0, 2.0, 3.0]] * 3], ["zero area"]),
])
def test_degenerate_facets(facets, words):
    with raises("facets", *words):
        gr.Wall(facets, name="bad")


@pytest.mark.parametrize("offset", [0.0, 1e3, 1e4])
def test_small_good_facets_far_from_origin_are_accepted(offset):
    """The degeneracy test must be about the facet's shape, not about where it is: a well-
    shaped 1 mm (3D) triangle or segment is valid at any position."""
    tri = np.array([[0.0, 0.0, 0.0], [1e-3, 0.0, 0.0], [0.5e-3, 0.866e-3, 0.0]]) + [offset, 0, 0]
    assert gr.Wall([tri]).n_facets == 1
    seg = np.array([[0.0, 0.0], [1e-3, 0.0]]) + [offset, 0]
    assert gr.Wall([seg]).n_facets == 1


@pytest.mark.parametrize("facets", [np.zeros((1, 2, 3)), np.zeros((1, 3, 2)), np.zeros((2, 4, 4)),
                                    np.zeros((3, 3)), np.zeros((0, 2, 2))])
def test_bad_facet_shapes(facets):
    with raises("facet"):
        gr.Wall(facets)


def test_nonfinite_facets():
    with raises("nan or inf"):
        gr.Wall([[[0.0, 0.0], [math.nan, 1.0]]])


@pytest.mark.parametrize("scene_dim,wall", [(3, "box2"), (2, "box3"), (2, "tri")])
def test_wall_dimension_mismatch(scene_dim, wall):
    w = {"box2": lambda: gr.walls.box((0, 0), (1, 1)),
         "box3": lambda: gr.walls.box((0, 0, 0), (1, 1, 1)),
         "tri": lambda: gr.Wall([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]])}[wall]()
    with raises("wall", f"{w.dim}d", f"{scene_dim}d"):
        gr.Scene(dim=scene_dim).add_wall(w)


def test_add_wall_needs_a_wall():
    with raises("wall", "gr.walls.box"):
        gr.Scene(dim=2).add_wall([[[0, 0], [1, 0]]])


@pytest.mark.parametrize("velocity", [(1.0, 0.0, 0.0), (math.nan, 0.0),
                                      lambda t: (1.0, 2.0, 3.0)])
def test_bad_wall_velocity(velocity):
    with raises("velocity", "2 finite"):
        gr.Wall([[[0.0, 0.0], [1.0, 0.0]]], velocity=velocity)


@pytest.mark.parametrize("remove_at", [-1.0, math.nan, math.inf])
def test_bad_remove_at(remove_at):
    with raises("remove_at", ">= 0"):
        gr.Wall([[[0.0, 0.0], [1.0, 0.0]]], remove_at=remove_at)


@pytest.mark.parametrize("lo,hi", [((0, 0), (1, 0)), ((0, 0), (1, 1, 1)), ((0,), (1,)),
                                   ((1, 1, 1), (0, 2, 2))])
def test_bad_box(lo, hi):
    with raises("box"):
        gr.walls.box(lo, hi)


# ----------------------------------------------------------------------------- run
@pytest.fixture(scope="module")
def small_sim():
    return gr.Simulation(one_ball_scene(2), model())


@pytest.mark.parametrize("kw,words", [({"steps": -1}, ["steps", ">= 0"]),
                                      ({"time": -1.0}, ["time", ">= 0"]),
                                      ({"time": math.nan}, ["time", "finite"]),
                                      ({"time": math.inf}, ["time", "finite"]),
                                      ({"steps": 3, "time": 0.01},
                                       ["exactly one", "steps", "time"]),
                                      ({}, ["exactly one", "steps", "time"])])
def test_bad_run_arguments(small_sim, kw, words):
    steps = small_sim.steps
    with raises(words[0], *words[1:]):
        small_sim.run(**kw)
    assert small_sim.steps == steps          # nothing ran


@pytest.mark.parametrize("steps", [2.5, math.nan])
def test_non_integer_steps(small_sim, steps):
    """run(steps=2.5) must not silently run 2 steps; NaN must not be numpy's ValueError."""
    before = small_sim.steps
    with raises("steps", "integer"):
        small_sim.run(steps=steps)
    assert small_sim.steps == before


def test_integer_like_steps_are_accepted(small_sim):
    before = small_sim.steps
    assert small_sim.run(steps=np.int64(3)) == 3
    assert small_sim.run(steps=0) == 0
    assert small_sim.run(time=0.0) == 0
    assert small_sim.steps == before + 3
