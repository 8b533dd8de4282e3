"""A contact law plugs in through the protocol alone (granular.contact.law).

The law here is written in this test file, as a new law module would be: a frozen
parameter dataclass, a record type, a compiled response registered for it. Nothing in the
cycle, the neighbour lists, the law of motion or the kernels is touched. It is a plain
normal spring with a constant stiffness (no friction, no history), so it must reproduce
``LinearModel(kn=K)`` without friction bit for bit, and it must refuse what it is not.
"""
import dataclasses
from collections import namedtuple

import numpy as np
import pytest

import granular as gr
from granular import _vec as V
from granular._jit import inline
from granular.contact.law import ContactLaw, register_response
from granular.errors import InputError

#: the scenes start with overlapping balls, on purpose (contacts from the first step)
pytestmark = pytest.mark.filterwarnings("ignore:Simulation.*start overlapping")

SpringParams = namedtuple("SpringParams", "k dp_nratio dp_sratio")


@inline
def spring_response(law, c, history, src, dst, dt, dim, friction, rotation, rolling):
    fn = law.k * c.delta                                     # Eq. (5) with a constant k
    return V.scale(c.normal, fn), V.ZERO, fn, 0.5 * fn * c.delta, 0.0, 0.0


register_response(SpringParams, spring_response)


@dataclasses.dataclass(frozen=True, kw_only=True)
class Spring(ContactLaw):
    k: float = 1e4

    def __post_init__(self):
        if not self.k > 0:
            raise InputError(f"Spring: k={self.k} must be > 0 [N/m].")

    def params(self):
        return SpringParams(float(self.k), 0.0, 0.0)

    def history_columns(self, dim):
        return ()

    def stiffness(self, r1, r2, dim):
        r1 = np.asarray(r1, dtype=float)
        return np.full(r1.shape, self.k), np.zeros(r1.shape)

    def stored_energy(self, delta, r1, r2, history, dim):
        return float(np.sum(0.5 * self.k * delta**2))


def _scene(dim, seed=0):
    rng = np.random.default_rng(seed)
    n = 12
    pos = np.column_stack([np.arange(n) % 4 * 0.019 + 0.02, np.arange(n) // 4 * 0.019 + 0.012]
                          + ([np.full(n, 0.03)] if dim == 3 else []))
    if dim == 3:
        pos = pos[:, [0, 2, 1]]
    scene = gr.Scene(dim=dim)
    scene.add_balls(pos, radius=0.01, density=1600.0, vel=rng.normal(0, 0.3, (n, dim)))
    scene.add_wall(gr.walls.box(np.zeros(dim), np.full(dim, 0.1)))
    return scene


@pytest.mark.parametrize("dim", [2, 3])
def test_a_new_law_plugs_in_and_matches_the_same_physics(dim):
    one = gr.Simulation(_scene(dim), Spring(k=2e4), dt=2e-5)
    two = gr.Simulation(_scene(dim), gr.LinearModel(kn=2e4), dt=2e-5)
    one.run(steps=800)
    two.run(steps=800)
    assert one.contacts.ball_ball.touching.any() or one.contacts.ball_facet.touching.any()
    for name in ("pos", "vel", "angular", "force"):
        assert np.array_equal(getattr(one.balls, name), getattr(two.balls, name)), name
    assert one.energy()["strain"] == two.energy()["strain"]
    assert one.contacts.ball_ball.history == {}
    assert abs(one.energy()["residual_relative"]) < 1e-2


def test_a_law_from_outside_the_package_leaves_the_kernel_cache_usable(tmp_path):
    """numba's cache index of a kernel lists every signature it was compiled for, and a
    process reads them all: a kernel cached for this file's law would break every later
    process that cannot import this file. Such kernels are not cached."""
    import os
    import subprocess
    import sys
    gr.Simulation(_scene(3), Spring(k=2e4), dt=2e-5).run(steps=5)
    script = ("import numpy as np, granular as gr\n"
              "s = gr.Scene(dim=3)\n"
              "s.add_balls([[0.02, 0.02, 0.0105], [0.04, 0.02, 0.0105]], 0.01)\n"
              "s.add_wall(gr.walls.box(np.zeros(3), np.full(3, 0.1)))\n"
              "gr.Simulation(s, gr.LinearModel(kn=2e4), dt=2e-5).run(steps=5)\n")
    out = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=dict(os.environ),
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]


def test_a_law_is_immutable_and_checked_again_on_replace():
    law = Spring(k=1e4)
    with pytest.raises(dataclasses.FrozenInstanceError):
        law.k = 5.0
    assert law.replace(k=3e4).k == 3e4
    with pytest.raises(InputError, match="k="):
        law.replace(k=-1.0)
    with pytest.raises(InputError, match="replace"):
        law.replace(mu=0.3)


def test_simulation_refuses_what_is_not_a_law():
    with pytest.raises(InputError, match="contact law"):
        gr.Simulation(_scene(2), dict(kn=1e4))
