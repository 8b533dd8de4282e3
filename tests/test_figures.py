"""granular.viz.figures.collapse_figure shows the paper's values: the PFC and test deposits
as outlines (checked against hand-computed corners), the comparison table, and the energy
in J per metre of thickness for 2D discs."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from granular.viz.figures import collapse_figure, paper_outlines


def _result(case=1, dim=2, custom=False):
    """A result dict as run_collapse returns it, for a made-up deposit of three balls."""
    L, H, S = {1: (0.2, 0.2, None), 5: (0.2, 0.4, 0.2)}[case]
    x = np.linspace(0.005, 0.995, 100)
    r = dict(case=case, dim=dim, particles=3, grains="balls", L=L, H=H, S=S,
             paper_particles=None if custom else 26961, height_m=0.19, height_mm=190.0,
             length_m=0.41, length_mm=410.0, angle_deg=30.0, profile_x=x,
             profile_h=np.clip(0.19 - 0.5 * x, 0, None), fit=(-0.5, 0.19, 0.0, 0.3),
             displacement=np.array([0.0, 0.1, 0.2]),
             energy_history=[[0.0] + [0.0] * 9, [0.1, 1.0, 0.1, -2.0, 0, 0.5, 0.3, 0, 0, 0.01]])
    if S is not None:
        r.update(baffle2_height_mm=150.0, baffle2_angle_deg=20.0)
    return r


def _sim(dim):
    pos = np.array([[0.05, 0.01], [0.1, 0.01], [0.3, 0.01]])
    if dim == 3:
        pos = np.insert(pos, 1, 0.2, axis=1)
    return SimpleNamespace(balls=SimpleNamespace(pos=pos, radius=np.full(3, 0.01)))


def test_table4_outlines_have_the_papers_height_slope_and_runout():
    out = paper_outlines(_result())
    (pfc_x, pfc_z, pfc_front), (test_x, test_z, test_front) = out.values()
    # test (Table 4, case 1): 200 mm, 420 mm, 29.5 deg: the slope's foot is
    # 0.2 / tan(29.5 deg) = 0.35350 m long, so the flat top ends at 0.42 - 0.35350 m
    np.testing.assert_allclose(test_x, [0.0, 0.06650, 0.42], atol=1e-5)
    np.testing.assert_allclose(test_z, [0.2, 0.2, 0.0])
    assert test_front == pytest.approx(0.42)
    # PFC: 173 mm, 461 mm, 23.4 deg: foot 0.173 / tan(23.4 deg) = 0.39978 m
    np.testing.assert_allclose(pfc_x, [0.0, 0.06122, 0.461], atol=1e-5)
    assert pfc_front == pytest.approx(0.461) and max(pfc_z) == pytest.approx(0.173)
    assert list(out)[1] == "test (lab): 200 mm, 420 mm, 29.5°"


def test_table5_outline_ends_at_baffle_2_at_its_height_and_angle():
    (label, (x, z, front)), = paper_outlines(_result(case=5)).items()
    assert label == "PFC (paper): 111 mm at baffle 2, 24.0°" and front is None
    assert (x[-1], z[-1]) == pytest.approx((0.4, 0.111))
    assert (z[0] - z[1]) / (x[1] - x[0]) == pytest.approx(math.tan(math.radians(24.0)))
    assert x[0] == pytest.approx(0.0)      # up to H = 0.4 would be past the wall: stops at 0


def test_a_custom_column_has_no_paper_outlines():
    assert paper_outlines(_result(custom=True)) == {}


@pytest.mark.parametrize("dim, unit", [(2, "J/m"), (3, "J")])
def test_the_figure_shows_the_paper_and_the_energy_unit(dim, unit):
    fig = collapse_figure(_sim(dim), _result(dim=dim))
    ax, ax_t, ax_e = fig.axes[:3]           # then the colour bar
    assert ax_e.get_ylabel() == f"energy [{unit}]"
    labels = ax.get_legend_handles_labels()[1]
    assert "PFC (paper): 173 mm, 461 mm, 23.4°" in labels
    cells = {c.get_text().get_text() for c in ax_t.tables[0].get_celld().values()}
    assert {"173", "461", "23.4", "200", "420", "29.5", "190", "410", "30.0"} <= cells
    assert ("26961" in cells) == (dim == 3)   # Table 2's count is of the 3D column
    kinetic = ax_e.get_lines()[1].get_ydata()
    np.testing.assert_allclose(kinetic, [0.0, 1.1])      # kinetic + rotational


def test_the_energy_panel_reads_a_json_records_labelled_table():
    from granular.scenes.collapse import ENERGY_HISTORY
    result = _result()
    rows = result["energy_history"]
    result["energy_history"] = dict(columns=list(ENERGY_HISTORY)[::-1],
                                    rows=[row[::-1] for row in rows])
    ax_e = collapse_figure(_sim(2), result).axes[2]
    np.testing.assert_allclose(ax_e.get_lines()[1].get_ydata(), [0.0, 1.1])
