"""Hostile inputs (issue 17): each is refused with an InputError that names the parameter,
or made to work; numpy's and Python's own conversion errors never reach the user."""
import math
import warnings

import numpy as np
import pytest

import granular as gr
from granular import InputError
from granular.errors import checked_array, checked_int
from granular.timestep import current_timestep

R = 0.01


def raises(*words):
    """pytest.raises(InputError) whose message contains every one of ``words``."""
    return _Raises(words)


class _Raises:
    def __init__(self, words):
        self.ctx = pytest.raises(InputError)
        self.words = words

    def __enter__(self):
        self.info = self.ctx.__enter__()
        return self.info

    def __exit__(self, *exc):
        out = self.ctx.__exit__(*exc)
        if out:
            msg = str(self.info.value).lower()
            for w in self.words:
                assert w.lower() in msg, f"message {msg!r} does not mention {w!r}"
        return out


def pair_scene(dim, gravity=True, speed=(0.1, 0.0), **kw):
    """Two balls of radius R at the middle of the unit box, touching (overlap 0.05 R),
    moving up at ``speed`` [m/s]."""
    scene = gr.Scene(dim=dim, gravity=None if gravity else (0.0,) * dim, **kw)
    pos = np.full((2, dim), 0.5)
    pos[1, 0] += 1.95 * R
    vel = np.zeros((2, dim))
    vel[:, -1] = speed
    scene.add_balls(pos, R, density=1000.0, vel=vel)
    return scene


# ------------------------------------------------------------------- the domain's bounds
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("end", [0, 1])
def test_a_nonfinite_domain_bound_is_refused(dim, bad, end):
    """A NaN bound made every 'outside' comparison False: the exit check never fired."""
    domain = [np.zeros(dim), np.ones(dim)]
    domain[end] = domain[end].copy()
    domain[end][-1] = bad
    with raises("domain", "nan or inf", "finite"):
        gr.Scene(dim=dim, domain=domain)


@pytest.mark.parametrize("dim", [2, 3])
def test_a_flat_or_inverted_domain_is_refused(dim):
    lo, hi = np.zeros(dim), np.ones(dim)
    flat = hi.copy()
    flat[0] = 0.0
    for domain in ((lo, flat), (hi, lo)):
        with raises("domain", "hi", "lo"):
            gr.Scene(dim=dim, domain=domain)


@pytest.mark.parametrize("domain", [5.0, (np.zeros(2),), ("a", "b"), ((0, 0), (1, "x"))])
def test_a_domain_that_is_not_two_points_is_refused(domain):
    with raises("domain"):
        gr.Scene(dim=2, domain=domain)


@pytest.mark.parametrize("dim", [2, 3])
def test_the_exit_check_fires_at_a_finite_domain(dim):
    """The accepted domain works: a ball thrown out of it is removed."""
    scene = gr.Scene(dim=dim, gravity=(0.0,) * dim, domain=(np.zeros(dim), np.ones(dim)))
    x = np.full(dim, 0.5)
    x[-1] = 0.98
    v = np.zeros(dim)
    v[-1] = 5.0
    scene.add_balls(x[None], R, density=1000.0, vel=v[None])
    sim = gr.Simulation(scene, gr.LinearModel(emod=1e6), on_exit="remove")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim.run(time=0.02)                     # 0.03 m to go at 5 m/s: 6 ms
    assert len(sim.balls) == 0 and len(sim.removed) == 1


# ------------------------------------------------------------------- a shear stiffness of 0
@pytest.mark.parametrize("fric", [0.3, 1e-6])
def test_zero_shear_stiffness_with_friction_is_refused(fric):
    with raises("ks=0", "fric", "ks > 0"):
        gr.LinearModel(kn=1e4, ks=0.0, fric=fric)
    with raises("ks=0"):
        gr.LinearModel(kn=1e4, ks=1.0, fric=fric).replace(ks=0.0)


@pytest.mark.parametrize("dim", [2, 3])
def test_zero_shear_stiffness_without_friction_keeps_the_ledger_finite(dim):
    """ks=0 with fric=0 is a frictionless model: it runs and the ledger balances."""
    scene = pair_scene(dim, gravity=False, domain=(np.zeros(dim), np.ones(dim)))
    with pytest.warns(UserWarning, match="start overlapping"):
        sim = gr.Simulation(scene, gr.LinearModel(kn=1e4, ks=0.0, fric=0.0))
    sim.run(steps=300)
    energy = sim.energy()
    assert all(math.isfinite(v) for v in energy.values()), energy
    assert abs(energy["residual_relative"]) < 1e-3


# ------------------------------------------------------------------- masses out of range
@pytest.mark.parametrize("dim,radius,density", [
    (2, 1e-170, 1000.0),     # r^2 = 1e-340: 0 in double precision
    (3, 1e-110, 1000.0),     # r^3 = 1e-330: 0
    (3, 1e-100, 1000.0),     # mass 4e-297, but its inertia 2/5 m r^2 ~ 1e-497: 0
    (2, 1e160, 1000.0),      # r^2 = 1e320: inf
    (3, 1e110, 1000.0),      # r^3 = 1e330: inf
    (2, R, 1e-320),          # a subnormal density: mass ~ 3e-324, inertia 0
    (3, R, 1e308),           # mass 4e302, inertia 2e298: large, finite, accepted
])
def test_a_mass_of_zero_or_inf_is_refused(dim, radius, density):
    radius = np.float64(radius)
    with np.errstate(over="ignore", under="ignore"):
        mass = density * (math.pi * radius**2 if dim == 2 else 4 / 3 * math.pi * radius**3)
        inertia = (0.5 if dim == 2 else 0.4) * mass * radius**2
    scene = gr.Scene(dim=dim)
    if 0.0 < mass < math.inf and 0.0 < inertia < math.inf:
        scene.add_balls(np.zeros((1, dim)), radius, density=density)
        assert scene.balls.mass[0] == pytest.approx(mass, rel=1e-12)
        return
    with raises("add_balls", "mass", "0 or inf", "[0]"):
        scene.add_balls(np.zeros((1, dim)), radius, density=density)
    assert len(scene.balls) == 0


@pytest.mark.parametrize("dim", [2, 3])
def test_a_clump_of_massless_pebbles_is_refused(dim):
    pebbles = np.zeros((2, dim))
    pebbles[1, 0] = 1e-200
    with raises("add_clump", "mass", "0 or inf"):
        gr.Scene(dim=dim).add_clump(pebbles, 1e-200, 1000.0)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kn,what", [(1e-320, "inf"), (1e308, "0.0")])
def test_an_automatic_timestep_of_zero_or_inf_is_refused(dim, kn, what):
    """Stiffnesses out of range give sqrt(m / k) = inf (kn subnormal) or 0 (4 kn = inf)."""
    with raises("critical timestep", what, "si units"):
        gr.Simulation(pair_scene(dim), gr.LinearModel(kn=kn))


# ------------------------------------------------------------------- conversion errors
RAGGED = [[0.0, 0.0], [1.0]]


def _scene2():
    return gr.Scene(dim=2)


def _box_wall():
    return gr.walls.box((0.0, 0.0), (1.0, 1.0))


CONVERSIONS = {
    "pos ragged": (lambda: _scene2().add_balls(RAGGED, R), ["add_balls", "pos", "ragged"]),
    "pos strings": (lambda: _scene2().add_balls([["a", "b"]], R), ["pos", "numbers"]),
    "pos numeric strings": (lambda: _scene2().add_balls([["0", "1"]], R), ["pos", "numbers"]),
    "radius string": (lambda: _scene2().add_balls([[0, 0]], "big"), ["radius", "numbers"]),
    "radius bool": (lambda: _scene2().add_balls([[0, 0]], True), ["radius", "true/false"]),
    "radius None": (lambda: _scene2().add_balls([[0, 0]], None), ["radius", "numbers"]),
    "density string": (lambda: _scene2().add_balls([[0, 0]], R, density="1e3"),
                       ["density", "numbers"]),
    "vel ragged": (lambda: _scene2().add_balls([[0, 0], [1, 1]], R, vel=RAGGED), ["vel"]),
    "omega string": (lambda: _scene2().add_balls([[0, 0]], R, omega="fast"), ["omega"]),
    "fixed string": (lambda: _scene2().add_balls([[0, 0]], R, fixed="yes"),
                     ["fixed", "true/false"]),
    "gravity string": (lambda: gr.Scene(dim=2, gravity="down"), ["gravity"]),
    "gravity ragged": (lambda: gr.Scene(dim=2, gravity=[0.0, [9.81]]), ["gravity"]),
    "dim float": (lambda: gr.Scene(dim=2.5), ["dim", "whole"]),
    "dim bool": (lambda: gr.Scene(dim=True), ["dim"]),
    "rotation string": (lambda: gr.Scene(dim=2, rotation="no"), ["rotation", "true"]),
    "facets ragged": (lambda: gr.Wall([[[0, 0], [1]]]), ["facets", "ragged"]),
    "facets strings": (lambda: gr.Wall([[["a", "b"], ["c", "d"]]]), ["facets", "numbers"]),
    "wall velocity string": (lambda: gr.Wall([[[0, 0], [1, 0]]], velocity="up"),
                             ["velocity"]),
    "remove_at string": (lambda: gr.Wall([[[0, 0], [1, 0]]], remove_at="soon"),
                         ["remove_at", "not a number"]),
    "box lo strings": (lambda: gr.walls.box(("a", "b"), (1, 1)), ["box", "lo"]),
    "baffle x string": (lambda: gr.walls.baffle("left", (0.0,), (1.0,)), ["baffle", "x"]),
    "baffle hi ragged": (lambda: gr.walls.baffle(0.0, (0.0, 0.0), (1.0, [1.0])),
                         ["baffle", "hi"]),
    "lift speed string": (lambda: gr.walls.lift("fast", 2), ["lift", "speed"]),
    "lift dim float": (lambda: gr.walls.lift(0.1, 2.5), ["lift", "dim"]),
    "clump pebbles ragged": (lambda: _scene2().add_clump(RAGGED, R, 1000.0),
                             ["add_clump", "pebble_pos"]),
    "clump density string": (lambda: _scene2().add_clump([[0, 0], [R, 0]], R, "x"),
                             ["add_clump", "density"]),
    "clump vel string": (lambda: _scene2().add_clump([[0, 0], [R, 0]], R, 1e3, vel="x"),
                         ["add_clump", "vel"]),
    "clumps seed float": (lambda: _scene2().add_clumps(
        gr.ClumpTemplate([[0, 0], [R, 0]], R), [[0.5, 0.5]], seed=1.5), ["seed", "whole"]),
    "clumps pos ragged": (lambda: _scene2().add_clumps(
        gr.ClumpTemplate([[0, 0], [R, 0]], R), RAGGED), ["add_clumps", "pos"]),
    "cluster gap string": (lambda: _scene2().add_cluster(
        [[0, 0], [2 * R, 0]], R, 1e3, gr.ParallelBond(kn=1e6, ks=1e6, tensile=1e5,
                                                      cohesion=1e5), gap="near"),
        ["add_cluster", "gap"]),
    "restitution string": (lambda: gr.restitution("low"), ["damping_ratio"]),
    "restitution ratio 1": (lambda: gr.restitution(1.0), ["damping_ratio", "< 1"]),
    "duration mass string": (lambda: gr.contact_duration(gr.LinearModel(kn=1e4), R,
                                                         m1="heavy", dim=2), ["m1"]),
}


@pytest.mark.parametrize("case", sorted(CONVERSIONS))
def test_conversion_errors_name_the_parameter(case):
    build, words = CONVERSIONS[case]
    with raises(*words):
        build()


def test_a_bad_cluster_gap_adds_no_balls():
    scene = gr.Scene(dim=2)
    bond = gr.ParallelBond(kn=1e6, ks=1e6, tensile=1e5, cohesion=1e5)
    with raises("gap", ">= 0"):
        scene.add_cluster([[0, 0], [2 * R, 0]], R, 1e3, bond, gap=-1.0)
    assert len(scene.balls) == 0


SIM_OPTIONS = [("local_damping", "some"), ("safety", "x"), ("skin", "x"), ("dt", "x"),
               ("max_overlap", "x"), ("max_step", None), ("max_initial_overlap", "x"),
               ("local_damping", True), ("safety", [0.5])]


@pytest.mark.parametrize("name,value", SIM_OPTIONS)
def test_simulation_options_that_are_not_numbers(name, value):
    with raises("Simulation", name, "not a number"):
        gr.Simulation(pair_scene(2), gr.LinearModel(emod=1e6), **{name: value})


def test_checked_int_takes_whole_numbers_only():
    assert checked_int("f", "n", 3) == 3
    assert checked_int("f", "n", np.int64(4)) == 4
    assert checked_int("f", "n", 5.0) == 5 and type(checked_int("f", "n", 5.0)) is int
    for bad in (1.5, True, "3", None, math.nan, math.inf, [1]):
        with raises("f: n=", "not a whole number"):
            checked_int("f", "n", bad)
    with raises("n=0", ">= 1"):
        checked_int("f", "n", 0, low=1)
    with raises("n=9", "between 1 and 8"):
        checked_int("f", "n", 9, low=1, high=8)


def test_checked_array_converts_or_names_the_parameter():
    out = checked_array("f", "x", [[1, 2], [3, 4]], shape=(None, 2))
    assert out.dtype == float and out.tolist() == [[1.0, 2.0], [3.0, 4.0]]
    source = np.zeros(3)
    assert checked_array("f", "x", source) is not source          # a copy, never a view
    with raises("f: x must have shape (n, 3)", "(2, 2)"):
        checked_array("f", "x", np.zeros((2, 2)), shape=(None, 3))
    with raises("f: x has nan or inf at rows [1]"):
        checked_array("f", "x", [[0.0], [math.nan]], items="rows")
    assert checked_array("f", "x", [math.nan], finite=False).shape == (1,)
    with raises("f: x must be true/false flags"):
        checked_array("f", "x", [0, 1], dtype=bool)
    assert checked_array("f", "x", [True, False], dtype=bool).tolist() == [True, False]


# ------------------------------------------------------------------- the current timestep
@pytest.mark.parametrize("dim", [2, 3])
def test_current_timestep_with_contacts_and_after_every_ball_has_left(dim):
    """Two touching balls: sqrt(m / (kn + ks)) by hand; once both have left the domain:
    inf (no contact limits the step) while the a-priori estimate stays as it was."""
    scene = pair_scene(dim, gravity=False, speed=5.0, domain=(np.zeros(dim), np.ones(dim)))
    model = gr.LinearModel(emod=1e6, kratio=1.0, fric=0.3)
    with pytest.warns(UserWarning, match="start overlapping"):
        sim = gr.Simulation(scene, model, on_exit="remove")
    mass = sim.balls.mass[0]
    kn = model.normal_stiffness(R, R, dim=dim)
    assert sim.critical_timestep(current=True) == pytest.approx(math.sqrt(mass / (2 * kn)),
                                                                rel=1e-9)
    prior = sim.critical_timestep()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim.run(time=0.2)                            # 0.5 m at 5 m/s: gone after 0.1 s
    assert len(sim.balls) == 0
    assert sim.critical_timestep(current=True) == math.inf
    assert current_timestep(sim.balls, model, None, dim) == math.inf
    assert sim.critical_timestep() == prior
