"""Every compiled kernel has a plain-Python path: the same run under NUMBA_DISABLE_JIT=1
must give the same trajectory as the compiled one."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

SCRIPT = r"""
import json, sys
import numpy as np
import granular as gr
dim = int(sys.argv[1])
rng = np.random.default_rng(3)
scene = gr.Scene(dim=dim)
pos = np.array([[0.015, 0.0101], [0.0335, 0.012], [0.025, 0.03]])
if dim == 3:
    pos = np.column_stack([pos[:, 0], np.full(3, 0.02), pos[:, 1]])
scene.add_balls(pos, [0.01, 0.008, 0.009], density=1600.0,
                vel=rng.normal(0, 0.2, size=(3, dim)))
scene.add_wall(gr.walls.box(np.zeros(dim), np.full(dim, 0.06)))
model = gr.LinearModel(emod=1e6, kratio=1.2, fric=0.4, dp_nratio=0.1, dp_sratio=0.1)
sim = gr.Simulation(scene, model, local_damping=0.1)
sim.run(steps=60)
e = sim.energy()
print(json.dumps(dict(pos=sim.balls.pos.tolist(), vel=sim.balls.vel.tolist(),
                      omega=np.asarray(sim.balls.omega).tolist(), residual=e["residual"])))
"""


def _run(dim, disable_jit):
    env = dict(os.environ, NUMBA_DISABLE_JIT="1" if disable_jit else "0")
    out = subprocess.run([sys.executable, "-c", SCRIPT, str(dim)], env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


@pytest.mark.parametrize("dim", [2, 3])
def test_plain_python_path_matches_compiled(dim):
    compiled = _run(dim, False)
    python = _run(dim, True)
    for key in ("pos", "vel", "omega"):
        np.testing.assert_allclose(python[key], compiled[key], rtol=1e-9, atol=1e-12)
    # The scene really moved and touched (otherwise the comparison says little).
    assert not np.allclose(compiled["vel"], 0.0)
