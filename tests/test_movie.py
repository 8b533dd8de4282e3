"""granular.viz.movie.CollapseMovie: the watcher's frames, its checks, and the files it
writes (read back with Pillow; the .mp4 only where ffmpeg is installed)."""
import numpy as np
import pytest

import granular as gr
from granular.errors import InputError
from granular.viz.movie import CollapseMovie


def _pile(dim=2):
    """Nine balls dropping onto the floor of a box 0.1 m wide (0.05 m deep in 3D)."""
    gravity = (0.0, -9.81) if dim == 2 else (0.0, 0.0, -9.81)
    scene = gr.Scene(dim=dim, gravity=gravity)
    x = np.linspace(0.02, 0.08, 3)
    pts = [(a, 0.02 + 0.02 * k) for k in range(3) for a in x]
    pos = np.array(pts) if dim == 2 else np.array([(a, 0.025, z) for a, z in pts])
    scene.add_balls(pos, radius=0.008, density=1600.0)
    hi = (0.1, 0.2) if dim == 2 else (0.1, 0.05, 0.2)
    scene.add_wall(gr.walls.box((0.0,) * dim, hi))
    return gr.Simulation(scene, gr.LinearModel(emod=1e6, kratio=1.0, fric=0.35))


def test_frames_hold_the_state_and_the_gif_has_one_image_each(tmp_path):
    sim = _pile()
    pos0 = sim.balls.pos.copy()
    movie = CollapseMovie(tmp_path / "pile.gif", every_s=0.02)
    assert movie.interval_s == 0.02
    movie(sim)
    for _ in range(3):
        sim.run(time=movie.interval_s)
        movie(sim)
    movie.finish(sim)                      # the last frame is this time's: not repeated
    assert len(movie) == 4
    t, xz, radius, disp, walls = movie.frames[-1]
    assert t == sim.time and xz.dtype == np.float32
    np.testing.assert_allclose(xz, sim.balls.pos, rtol=1e-6)
    np.testing.assert_allclose(disp, 1e3 * np.linalg.norm(sim.balls.pos - pos0, axis=1),
                               rtol=1e-5)
    assert disp.max() > 1.0                # the balls fell (mm)
    assert walls.shape == (3, 2, 2)        # floor and two sides (open top)
    from PIL import Image
    with Image.open(movie.write()) as gif:
        assert gif.n_frames == 4


def test_finish_adds_the_last_frame_after_the_last_call(tmp_path):
    sim = _pile()
    movie = CollapseMovie(tmp_path / "pile.gif", every_s=0.01)
    movie(sim)
    sim.run(time=0.005)
    movie.finish(sim)
    assert [f[0] for f in movie.frames] == [0.0, sim.time]


def test_3d_is_the_x_z_projection_without_the_side_walls(tmp_path):
    sim = _pile(dim=3)
    movie = CollapseMovie(tmp_path / "pile.gif", slab_m=0.004)
    movie(sim)
    _, xz, _, disp, walls = movie.frames[0]
    np.testing.assert_allclose(xz, sim.balls.pos[:, [0, 2]], rtol=1e-6)
    assert np.all(disp == 0.0)
    # the box: floor and the two ends (two triangles each), not the y = 0, 0.05 sides
    assert walls.shape == (6, 3, 2)
    assert sorted({round(float(v), 3) for v in walls[:, :, 0].ravel()}) == [0.0, 0.1]


def test_the_cap_keeps_every_second_frame(tmp_path):
    sim = _pile()
    movie = CollapseMovie(tmp_path / "pile.gif", every_s=0.001, max_frames=4)
    for _ in range(10):            # kept: calls 1, 3 (then 1, 5), 9
        movie(sim)
        sim.run(time=0.001)
    times = [f[0] for f in movie.frames]
    assert len(times) == 3
    steps = np.diff(times)
    np.testing.assert_allclose(steps, steps[0], atol=1.01 * sim.dt)   # evenly spaced
    assert steps[0] > 3.5e-3                               # at 4 intervals now


@pytest.mark.parametrize("path, word", [("m.avi", ".mp4 or .gif"),
                                         ("no/such/dir/m.gif", "does not exist"),
                                         (3, "file name")])
def test_bad_paths_are_refused_before_any_run(tmp_path, path, word):
    target = tmp_path / path if isinstance(path, str) else path
    with pytest.raises(InputError, match=word):
        CollapseMovie(target)


def test_bad_numbers_are_refused(tmp_path):
    for kwargs in (dict(every_s=0), dict(every_s=float("nan")), dict(fps=-1),
                   dict(slab_m=0.0)):
        with pytest.raises(InputError, match=next(iter(kwargs))):
            CollapseMovie(tmp_path / "m.gif", **kwargs)
    with pytest.raises(InputError, match="no frame"):
        CollapseMovie(tmp_path / "m.gif").write()


def test_mp4_without_ffmpeg_says_how_to_get_it(tmp_path, monkeypatch):
    from matplotlib import animation
    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    with pytest.raises(InputError, match="install it .*ffmpeg.* or write a .gif"):
        CollapseMovie(tmp_path / "m.mp4")


def test_mp4_is_written_with_ffmpeg(tmp_path):
    from matplotlib import animation
    if not animation.writers.is_available("ffmpeg"):
        pytest.skip("ffmpeg is not installed")
    sim = _pile()
    movie = CollapseMovie(tmp_path / "pile.mp4", every_s=0.02)
    movie(sim)
    sim.run(time=0.02)
    movie.finish(sim)
    path = movie.write()
    with open(path, "rb") as f:
        assert f.read(12)[4:8] == b"ftyp"                  # an MP4 container


def test_the_collapse_loop_calls_it_at_each_interval_and_at_the_end(tmp_path):
    from granular.scenes.collapse import run_collapse
    movie = CollapseMovie(tmp_path / "c.gif", every_s=0.04)
    sim, result = run_collapse(case=1, dim=2, scale=3.0, max_time=0.1, watchers=[movie])
    times = [f[0] for f in movie.frames]
    assert times[0] == 0.0 and times[-1] == sim.time
    np.testing.assert_allclose(times[1:3], [0.04, 0.08], atol=1.01 * sim.dt)
    np.testing.assert_allclose(movie.frames[-1][3], 1e3 * result["displacement"], rtol=1e-5)
    assert len(movie.frames[0][4]) == len(movie.frames[-1][4])   # baffle 1 out from t = 0
