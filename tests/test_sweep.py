"""Parameter sweeps on Dask give exactly the serial results."""
import pytest

from granular.tools.calibrate import calibration_summary, run_calibration
from granular.tools.sweep import run_sweep


def _square_plus(job):
    a, b = job
    return a * a + b


def test_run_sweep_keeps_the_order_of_the_jobs():
    jobs = [(a, 0.5 * a) for a in range(7)]
    assert run_sweep(_square_plus, jobs, scheduler="serial") == [_square_plus(j) for j in jobs]
    assert run_sweep(_square_plus, jobs, workers=2) == [_square_plus(j) for j in jobs]
    assert run_sweep(_square_plus, []) == []


@pytest.mark.slow   # four collapses, two of them on a local Dask cluster
def test_calibration_on_a_local_cluster_equals_the_serial_run():
    """Two grid points of a small 2D case-1 collapse: every figure is bit-identical."""
    kw = dict(frics=[0.35], rr_frics=[0.2, 0.5], restitutions=[0.4], dim=2, scale=3.0,
              cases=(1,))
    serial = run_calibration(scheduler="serial", **kw)
    parallel = run_calibration(workers=2, **kw)
    strip = [[(p["fric"], p["rr_fric"], p["restitution"], p["error"],
               {c: {k: v for k, v in r.items() if k != "wall_s"} for c, r in p["cases"].items()})
              for p in points] for points in (serial, parallel)]
    assert strip[0] == strip[1]
    assert serial[0]["cases"][1]["length_mm"] != serial[1]["cases"][1]["length_mm"]
    text = calibration_summary(serial, dim=2, scale=3.0)
    assert text.startswith("granular calibrate: 2 points x cases 1, 2D, scale 3.0")
    assert text.splitlines()[-1].startswith(f"best: fric 0.35, rr_fric {serial[0]['rr_fric']}")


@pytest.mark.parametrize("bad", [0, -1])
def test_run_sweep_refuses_no_workers(bad):
    from granular.errors import InputError
    with pytest.raises(InputError, match="workers"):
        run_sweep(_square_plus, [(1, 2)], workers=bad)
