"""The command line: the README's main job runs and writes its figure."""
import subprocess
import sys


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
