"""The ParaView screenshot of docs/paraview.md: a 3D deposit rendered headless (not part of CI).

    python benchmarks/paraview_render.py [--out docs/assets/paraview_deposit.png]

runs case 1 in 3D with radii x2 (3,150 spheres, about two minutes on one core), writes
it with ``granular.io.write_vtk`` to ``--vtk-dir`` (default /tmp/paraview_deposit;
``--reuse`` skips the run when the files are there), then renders it with ParaView's
Python: ``pvpython --force-offscreen-rendering benchmarks/paraview_render.py --render DIR
OUT`` (Debian: ``apt-get install paraview xvfb``; Debian's ParaView draws through X,
so without a display the render runs under ``xvfb-run``). The picture is what docs/paraview.md
describes doing by hand: the Glyph filter (spheres scaled by ``radius``, scale factor 2,
every point), coloured by the magnitude of ``displacement``, and the walls half
transparent.
"""
import argparse
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SIZE = (1400, 800)          # [px]


def render(directory, out):
    """In pvpython: the balls as glyphs, the walls see-through; a PNG at ``out``."""
    import paraview.simple as pv

    balls = pv.XMLUnstructuredGridReader(
        FileName=[os.path.join(directory, "deposit_balls.vtu")])
    walls = pv.XMLUnstructuredGridReader(
        FileName=[os.path.join(directory, "deposit_walls.vtu")])
    glyph = pv.Glyph(Input=balls, GlyphType="Sphere")
    glyph.ScaleArray = ["POINTS", "radius"]
    glyph.ScaleFactor = 2.0                  # the unit sphere source has radius 0.5
    glyph.GlyphMode = "All Points"
    glyph.GlyphType.ThetaResolution = 18
    glyph.GlyphType.PhiResolution = 12
    view = pv.CreateView("RenderView")
    view.ViewSize = list(SIZE)
    view.OrientationAxesVisibility = 0
    view.Background = [1.0, 1.0, 1.0]
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0
    shown = pv.Show(glyph, view)
    pv.ColorBy(shown, ("POINTS", "displacement", "Magnitude"))
    lut = pv.GetColorTransferFunction("displacement")
    lut.ApplyPreset("Viridis (matplotlib)", True)
    bar = pv.GetScalarBar(lut, view)
    bar.Title = "displacement [m]"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0.1, 0.1, 0.1]
    box = pv.Show(walls, view)
    box.ColorArrayName = ["POINTS", ""]
    box.DiffuseColor = box.AmbientColor = [0.55, 0.6, 0.7]
    box.Opacity = 0.25
    merged = pv.Clean(Input=pv.ExtractSurface(Input=walls))   # facets share their corners
    edges = pv.Show(pv.FeatureEdges(Input=merged), view)      # the box's edges, no diagonals
    edges.ColorArrayName = ["POINTS", ""]
    edges.DiffuseColor = edges.AmbientColor = [0.3, 0.3, 0.3]
    pv.Render(view)                          # the first render resets the camera
    view.CameraFocalPoint = [0.3, 0.2, 0.04]
    view.CameraPosition = [1.05, -1.1, 0.75]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraViewAngle = 30.0
    pv.Render(view)
    pv.SaveScreenshot(out, view, ImageResolution=list(SIZE))


def write_deposit(directory, reuse):
    """Run the collapse and write it with granular.io (unless ``reuse`` finds the files)."""
    if reuse and os.path.exists(os.path.join(directory, "deposit_balls.vtu")):
        return
    sys.path.insert(0, os.path.join(HERE, ".."))
    from granular import io
    from granular.scenes.collapse import column_scene, run_collapse

    scene, _ = column_scene(1, 3, 2.0)       # the column at the start (cached packing)
    sim, result = run_collapse(case=1, dim=3, scale=2.0)
    os.makedirs(directory, exist_ok=True)
    io.write_vtk(sim, os.path.join(directory, "deposit"), reference=scene.balls.pos)
    print(f"{len(sim.balls)} spheres, at {result['end']} after {sim.time:.2f} s: height "
          f"{result['height_mm']:.0f} mm, length {result['length_mm']:.0f} mm")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=os.path.join(HERE, "..", "docs", "assets",
                                                  "paraview_deposit.png"))
    p.add_argument("--vtk-dir", default="/tmp/paraview_deposit")
    p.add_argument("--reuse", action="store_true", help="keep the files of an earlier run")
    p.add_argument("--render", nargs=2, metavar=("DIR", "OUT"),
                   help="(inside pvpython) render DIR's files to OUT")
    args = p.parse_args(argv)
    if args.render:
        render(*args.render)
        sys.stdout.flush()
        os._exit(0)      # Debian's pvpython under Xvfb fails its GLX teardown once saved
    write_deposit(args.vtk_dir, args.reuse)
    cmd = ["pvpython", "--force-offscreen-rendering", os.path.abspath(__file__), "--render",
           args.vtk_dir, os.path.abspath(args.out)]
    if not os.environ.get("DISPLAY") and shutil.which("xvfb-run"):
        cmd = ["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24"] + cmd   # Debian's is X-only
    subprocess.run(cmd, check=True)
    print(f"wrote {args.out} ({os.path.getsize(args.out) / 1e3:.0f} kB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
