"""Running cycles: run(time=...) adds up, and the run's own options are checked."""
import numpy as np
import pytest

import granular as gr
from granular.scenes.pile import lattice_pile


@pytest.fixture(scope="module")
def make():
    def make_sim(dim=2):
        return gr.Simulation(lattice_pile(dim, 12, seed=1), gr.LinearModel(emod=1e6, fric=0.3))
    return make_sim


def test_four_runs_of_t_take_the_cycles_of_one_run_of_4t(make):
    once, pieces = make(), make()
    T = 10.5 * once.dt                        # not a whole number of steps
    once.run(time=4 * T)
    counts = [pieces.run(time=T) for _ in range(4)]
    assert once.steps == pieces.steps == 42 and counts == [11, 10, 11, 10]
    assert np.array_equal(once.balls.pos, pieces.balls.pos)


def test_run_by_steps_in_between_restarts_the_clock_from_now(make):
    sim = make()
    T = 10.5 * sim.dt
    assert sim.run(time=T) == 11
    sim.run(steps=3)
    assert sim.run(time=T) == 11               # counted from where the clock stands


def test_run_time_zero_and_exact_multiples(make):
    sim = make()
    assert sim.run(time=0.0) == 0
    assert sim.run(time=5 * sim.dt) == 5


@pytest.mark.parametrize("kwargs, words", [
    (dict(steps=10, every=float("nan")), "every=nan"),
    (dict(steps=10, every=0), "every=0 must be >= 1"),
    (dict(steps=10, callback="not callable"), "callback='not callable' must be callable"),
    (dict(steps=1.5), "steps=1.5 is not a whole number"),
    (dict(time=float("nan")), "time=nan must be finite"),
    (dict(time=-1.0), "time=-1.0 must be >= 0"),
])
def test_bad_run_options_are_refused_before_a_cycle(make, kwargs, words):
    sim = make()
    with pytest.raises(gr.InputError, match=words.replace("(", r"\(")):
        sim.run(**kwargs)
    assert sim.steps == 0


@pytest.mark.parametrize("threads", [1.5, 0, "2", True])
def test_threads_must_be_a_whole_count(threads):
    with pytest.raises(gr.InputError, match="threads="):
        gr.Simulation(lattice_pile(2, 4), gr.LinearModel(emod=1e6), threads=threads)


def test_an_event_must_be_callable_when_scheduled(make):
    with pytest.raises(gr.InputError, match="must be callable"):
        make().at(0.1, "not callable")
