"""The command line: the README's main job runs and writes its figure."""
import subprocess
import sys

import pytest


def test_demo_prints_ledger_and_saves_figure(tmp_path):
    fig = tmp_path / "demo.png"
    out = subprocess.run([sys.executable, "-m", "granular.cli", "demo", "--n", "120",
                          "--time", "0.05", "--plot", str(fig), "--quiet"],
                         check=True, capture_output=True, text=True).stdout
    for word in ("kinetic", "strain", "friction_loss", "dashpot_loss", "residual"):
        assert word in out
    assert fig.exists() and fig.stat().st_size > 10_000


def test_demo_3d_without_figure():
    out = subprocess.run([sys.executable, "-m", "granular.cli", "demo", "--dim", "3",
                          "--n", "60", "--time", "0.02", "--plot", "", "--quiet"],
                         check=True, capture_output=True, text=True).stdout
    assert "spheres" in out and "figure saved" not in out


@pytest.mark.slow   # builds the 3D packing of case 5 (about 25 s on two cores, fresh cache)
def test_export_writes_a_liggghts_deck_of_the_case(tmp_path):
    out = subprocess.run([sys.executable, "-m", "granular.cli", "export", "--liggghts",
                          str(tmp_path), "--case", "5", "--scale", "3", "--steps", "100"],
                         check=True, capture_output=True, text=True).stdout
    assert "3 walls" in out
    deck = (tmp_path / "in.granular").read_text()
    # baffle 1 (wall 1) goes at t = 0, before the only run; baffle 2 (wall 2) stays
    assert deck.index("unfix wall1") < deck.index("run 100")
    assert "unfix wall2" not in deck
    assert (tmp_path / "meshes" / "wall2.stl").exists()


def test_bench_vs_liggghts_says_when_liggghts_is_missing(tmp_path):
    import os
    env = dict(os.environ, PATH=str(tmp_path), GRANULAR_LIGGGHTS="")
    proc = subprocess.run([sys.executable, "-m", "granular.cli", "bench", "--vs-liggghts"],
                          capture_output=True, text=True, env=env)
    assert proc.returncode == 2 and "LIGGGHTS not found" in proc.stdout
