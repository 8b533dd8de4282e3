"""Numerical-stability ("hard case") tests of the engine.

Each test drives the engine into a regime where explicit DEM codes typically go wrong:
fast impacts on walls and wall seams, timesteps at and beyond the stability limit, strongly
polydisperse packings, long static holds, packings created too tight, balls leaving the
domain. Every test is parametrised over the dimension and asserts a physical bound (no
tunnelling, bounded energy, a closed energy ledger, no creep) or a clean refusal.

Material is the source study's (Table 1): R = 4 mm, rho = 1600 kg/m^3, E* = 1e6 Pa,
kn/ks = 1, mu = 0.35, unless a test says otherwise.
"""
import warnings

import numpy as np
import pytest

import granular as gr
from granular.neighbors import brute_force_pairs
from granular.scenes import lattice_pile, settled_pile

R = 0.004
RHO = 1600.0
EMOD = 1e6
FRIC = 0.35
G = 9.81

DIMS = pytest.mark.parametrize("dim", [2, 3], ids=["2d", "3d"])


def paper_model(**kw):
    kw.setdefault("fric", FRIC)
    return gr.LinearModel(emod=EMOD, kratio=1.0, **kw)


def vertical(dim, value):
    v = np.zeros(dim)
    v[-1] = value
    return v


def floor(dim, half=0.05):
    """A floor at height 0 made of two facets that meet at the origin.

    2D: two segments sharing the vertex (0, 0). 3D: a square split along its diagonal
    (-h, -h)-(h, h) into two triangles, so the origin lies on the seam.
    """
    h = half
    if dim == 2:
        facets = [[[-h, 0.0], [0.0, 0.0]], [[0.0, 0.0], [h, 0.0]]]
    else:
        a, b, c, d = [-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]
        facets = [[a, b, c], [a, c, d]]
    return gr.Wall(facets, name="floor")


def mechanical(e):
    return e["kinetic"] + e["rotational"] + e["gravity"] + e["strain"]


def all_finite(sim):
    b = sim.balls
    return all(np.all(np.isfinite(a)) for a in (b.pos, b.vel, b.angular, b.force))


def listed_pairs(sim):
    """The simulation's candidate pairs as a set of (i, j), i < j (and no duplicates)."""
    owner, pair_j = sim.contacts.ball_ball.pairs.T
    lo = np.minimum(owner, pair_j)
    hi = np.maximum(owner, pair_j)
    pairs = set(zip(lo.tolist(), hi.tolist()))
    assert len(pairs) == pair_j.shape[0], "a pair is listed twice"
    assert np.all(owner != pair_j), "a ball is paired with itself"
    return pairs


def brute_pairs(pos, radius, skin):
    i, j = brute_force_pairs(np.ascontiguousarray(pos), radius, skin)
    return set(zip(i.tolist(), j.tolist()))


def check_pair_list(sim):
    """The Verlet list equals brute force at its build positions and covers all contacts now."""
    listed = listed_pairs(sim)
    assert listed == brute_pairs(sim.neighbours.pos_at_build, sim.balls.radius, sim.skin)
    touching = brute_pairs(sim.balls.pos, sim.balls.radius, 0.0)
    assert touching <= listed, f"contacts missing from the list: {sorted(touching - listed)[:5]}"
    return listed, touching


def scene_from(balls, walls, dim, vel=None, domain=None, first=None):
    """A new scene holding ``balls`` (a settled state), optionally with one ball in front."""
    scene = gr.Scene(dim=dim, domain=domain)
    if first is not None:
        scene.add_balls(**first)
    scene.add_balls(balls["pos"], balls["radius"], density=balls["density"], vel=vel)
    for w in walls:
        scene.add_wall(w)
    return scene


# ---------------------------------------------------------------------------------------
# A settled dense pile, shared by the hold, timestep and domain tests (settling is the
# expensive part). 2D: 150 discs; 3D: 100 spheres. Settled means translational kinetic
# energy below 1e-8 of sum(m g R), reached by continuing settled_pile() in chunks.
SETTLE_N = {2: 150, 3: 100}


@pytest.fixture(scope="module", params=[2, 3], ids=["2d", "3d"])
def settled(request):
    dim = request.param
    sim = settled_pile(dim, SETTLE_N[dim], seed=3)
    e_ref = float(np.sum(sim.balls.mass * G * sim.balls.radius))
    for _ in range(60):
        if sim.energy()["kinetic"] < 1e-8 * e_ref:
            break
        sim.run(steps=2000)
    else:
        pytest.fail(f"the {dim}D pile did not settle: KE={sim.energy()['kinetic']:.3g} J")
    b = sim.balls
    state = dict(pos=b.pos.copy(), radius=b.radius.copy(), density=b.density.copy())
    return dict(dim=dim, sim=sim, state=state, walls=list(sim.walls), e_ref=e_ref)


# ---------------------------------------------------------------------------------------
# 1. Fast impact on a floor facet
@DIMS
@pytest.mark.parametrize("where", ["face", "seam"])
def test_fast_impact_does_not_tunnel_and_rebounds(dim, where):
    """10 m/s onto a floor: the centre stays above it every step, the ball rebounds.

    The 'seam' case hits the vertex/edge shared by the floor's two facets: the contact must
    count once (the overlap matches the single-contact value) and push straight up.
    """
    x0 = np.zeros(dim) if where == "seam" else np.r_[np.full(dim - 1, 0.02), 0.0]
    x0[-1] = 3.0 * R
    if where == "face" and dim == 3:
        x0[1] = -0.02                       # inside one triangle, off the diagonal
    v0 = 10.0
    scene = gr.Scene(dim=dim, domain=(vertical(dim, -0.05) - 0.06, vertical(dim, 0.1) + 0.06))
    scene.add_balls([x0], R, density=RHO, vel=[vertical(dim, -v0)])
    scene.add_wall(floor(dim))
    model = paper_model()
    # The paper material is soft for 10 m/s: the analytic peak overlap is v sqrt(m/kn) =
    # 0.50 R (2D) / 0.46 R (3D), at the default max_overlap=0.5; allow it explicitly.
    sim = gr.Simulation(scene, model, max_overlap=0.75)
    lowest = [x0[-1]]
    lateral = [0.0]

    def watch(s):
        p = s.balls.pos[0]
        lowest.append(p[-1])
        lateral.append(float(np.linalg.norm(p[:-1] - x0[:-1])))
        assert p[-1] > 0.0, f"ball centre passed through the floor at t={s.time:.3g}"

    sim.run(time=3e-3, callback=watch)
    assert all_finite(sim)
    vz = sim.balls.vel[0, -1]
    assert vz > 0.95 * v0, f"no elastic rebound: vz={vz:.3f} m/s"
    assert sim.balls.pos[0, -1] > R
    assert max(lateral) < 1e-9, "a normal impact pushed the ball sideways"
    kn = model.normal_stiffness(R, dim=dim)
    m = sim.balls.mass[0]
    v_hit = np.sqrt(v0**2 + 2 * G * 2 * R)
    delta = v_hit * np.sqrt(m / kn) + m * G / kn
    assert R - min(lowest) == pytest.approx(delta, rel=0.03), \
        "peak overlap differs from one linear contact (doubled at a seam, or missed)"
    assert abs(sim.energy()["residual_relative"]) < 1e-2


@DIMS
def test_fast_impact_overlap_limit_refuses(dim):
    """Below the impact's peak overlap, max_overlap stops the run instead of tunnelling.

    StabilityError promises the state of a completed step ("nothing computed is lost"):
    positions, velocities and forces of one time, so the energy ledger still closes.
    """
    scene = gr.Scene(dim=dim, domain=(vertical(dim, -0.05) - 0.06, vertical(dim, 0.1) + 0.06))
    scene.add_balls([vertical(dim, 3.0 * R) + 0.01 * (1 - vertical(dim, 1))], R, density=RHO,
                    vel=[vertical(dim, -10.0)])
    scene.add_wall(floor(dim))
    sim = gr.Simulation(scene, paper_model(), max_overlap=0.3)
    with pytest.raises(gr.StabilityError, match="overlap"):
        sim.run(time=3e-3)
    assert all_finite(sim)
    overlap = 1.0 - sim.balls.pos[0, -1] / R
    assert 0.3 < overlap < 0.3 + 10.0 * sim.dt / R, "stopped far from the limit"
    assert sim.time == pytest.approx(sim.steps * sim.dt)
    assert abs(sim.energy()["residual_relative"]) < 1e-2, \
        "the refusal left a torn state (positions, velocities and forces of different times)"


@DIMS
@pytest.mark.parametrize("case", ["initial_speed", "gained_speed"])
def test_step_longer_than_max_step_is_refused(dim, case):
    """With force_dt and a dt whose step moves a ball > max_step R, the run refuses.

    'initial_speed': the ball starts at 10 m/s, 1 R above the floor; dt = 1 ms makes the
    very first step 2.5 R long, which would put its centre below the floor.
    'gained_speed': the ball falls from rest and becomes too fast for dt after ~100 steps.
    Either way StabilityError (naming dt) must come before any step longer than the limit,
    and the state left behind is finite and on the right side of the floor.
    """
    dt = 1e-3
    if case == "initial_speed":
        x0, v0 = vertical(dim, 2.0 * R), vertical(dim, -10.0)
    else:
        x0, v0 = vertical(dim, 0.3), np.zeros(dim)
    scene = gr.Scene(dim=dim, domain=(vertical(dim, -0.05) - 0.06, vertical(dim, 0.4) + 0.06))
    scene.add_balls([x0], R, density=RHO, vel=[v0])
    scene.add_wall(floor(dim))
    sim = gr.Simulation(scene, paper_model(), dt=dt, force_dt=True, max_overlap=10.0)
    steps = []
    last = [sim.balls.pos[0].copy()]

    def watch(s):
        p = s.balls.pos[0].copy()
        steps.append(float(np.linalg.norm(p - last[0])) / R)
        last[0] = p

    with pytest.raises(gr.StabilityError, match=r"\bdt\b"):
        sim.run(steps=1000, callback=watch)
    assert all_finite(sim)
    assert sim.time == pytest.approx(sim.steps * dt)
    assert max(steps, default=0.0) <= sim.max_step + 1e-12, \
        f"a step of {max(steps):.2f} R ran before the refusal (limit {sim.max_step})"
    assert sim.balls.pos[0, -1] > 0.0, "the ball tunnelled through the floor"
    assert abs(sim.energy()["residual_relative"]) < 1e-6     # free flight: exact


def test_first_half_kick_uses_initial_forces():
    """Velocity Verlet is exact for a constant force: free fall gives v = -g t exactly.

    Checked in 2D and 3D in one test (cheap). Fails if the first half kick of a run uses
    zero force instead of F(0) (the velocity then lags by g dt/2 for ever).
    """
    for dim in (2, 3):
        scene = gr.Scene(dim=dim, domain=(np.full(dim, -10.0), np.full(dim, 10.0)))
        scene.add_balls([np.zeros(dim)], R, density=RHO)
        sim = gr.Simulation(scene, paper_model(), dt=2e-5)
        sim.run(steps=100)
        t = sim.time
        assert sim.balls.vel[0, -1] == pytest.approx(-G * t, rel=1e-9), f"{dim}D velocity"
        assert sim.balls.pos[0, -1] == pytest.approx(-0.5 * G * t * t, rel=1e-9), f"{dim}D position"


# ---------------------------------------------------------------------------------------
# 2. Polydisperse 10:1 pile
def random_packing(dim, radii, lo, hi, rng, gap=1.05, tries=4000):
    """Random sequential placement of ``radii`` (largest first) in the box lo..hi."""
    order = np.argsort(-radii)
    placed = np.zeros((len(radii), dim))
    done = []
    for k in order:
        r = radii[k]
        for _ in range(tries):
            p = rng.uniform(lo + gap * r, hi - gap * r)
            if all(np.linalg.norm(placed[q] - p) > gap * (r + radii[q]) for q in done):
                break
        else:
            raise RuntimeError("random_packing: box too full")
        placed[k] = p
        done.append(k)
    return placed


def layered_packing(dim, r_large, r_small, per_axis, pattern, rng, pitch=2.1):
    """Square layers bottom-up, 'L' of large and 'S' of small balls, slightly jittered.

    The box is ``per_axis`` large pitches wide; returns (pos, radii, width, height).
    """
    width = per_axis * pitch * r_large
    pos, radii, z = [], [], 0.0
    for kind in pattern:
        r = r_large if kind == "L" else r_small
        m = int(width // (pitch * r))
        ticks = (np.arange(m) + 0.5) * pitch * r + 0.5 * (width - m * pitch * r)
        grid = np.meshgrid(*([ticks] * (dim - 1)), indexing="ij")
        layer = np.stack([g.ravel() for g in grid] + [np.full(grid[0].size, z + 1.05 * r)], axis=1)
        layer[:, :-1] += rng.uniform(-0.02, 0.02, size=layer[:, :-1].shape) * pitch * r
        pos.append(layer)
        radii.append(np.full(len(layer), r))
        z += pitch * r
    return np.concatenate(pos), np.concatenate(radii), width, z


#: Direct contact stiffness [N/m] of the 10:1 test (see its docstring).
POLY_KN = {2: 1e6, 3: 5e3}


@DIMS
def test_polydisperse_10_to_1_pile_settles(dim):
    """Large (R = 4 mm) and small (0.4 mm) balls poured into a box and settled.

    2D: 12 large and 300 small discs mixed at random (random sequential placement).
    3D: a layer of 2x2 large spheres, a layer of 400 small ones, 2x2 large on top (408
    balls; a random 3D mix that settles into a real pile needs thousands of small balls).
    Small balls percolate through the pores of the large ones and get pressed against the
    walls and the floor by them. Energy stays bounded by the potential drop at all times,
    nothing turns NaN, nobody leaves the box, the pile settles and the neighbour list
    equals brute force (checked at several times, not only at the end).

    Stiffness: with the deformability rule, small-large contacts get kn = A E / (R + r)
    with A from the small radius, 11x (2D) or 110x (3D) softer than a small ball's wall
    contact that sets dt. A large ball landing on a small one trapped against the floor
    then overlaps it by ~4.9 v[m/s] r (3D, E = 1e6, independent of scale): at 0.2 m/s the
    run is (rightly) stopped by max_overlap. A direct kn = ks the same for every contact
    keeps those impacts below ~0.2 r at a similar dt; 2D uses 1e6 N/m, 3D 5e3 N/m.
    """
    rng = np.random.default_rng(7)
    r_large, r_small = R, R / 10
    if dim == 2:
        radii = np.r_[np.full(12, r_large), np.full(300, r_small)]
        rng.shuffle(radii)
        width, height = 0.05, 0.04
        lo, hi = np.zeros(dim), np.array([width, height])
        pos = random_packing(dim, radii, lo, hi, rng)
        duration = 0.25
    else:
        pos, radii, width, height = layered_packing(dim, r_large, r_small, 2, "LSL", rng)
        lo = np.zeros(dim)
        duration = 0.06
    scene = gr.Scene(dim=dim)
    scene.add_balls(pos, radii, density=RHO)
    box_hi = np.full(dim, width)
    box_hi[-1] = 2.0 * height
    scene.add_wall(gr.walls.box(lo, box_hi))
    kn = POLY_KN[dim]
    sim = gr.Simulation(scene, gr.LinearModel(kn=kn, ks=kn, fric=FRIC), local_damping=0.7)
    assert sim.initial_overlaps["count"] == 0
    e0 = sim.energy()
    worst = [0.0]

    def watch(s):
        e = s.energy()
        assert np.isfinite(mechanical(e)) and all_finite(s)
        drop = e0["gravity"] - e["gravity"]
        moving = e["kinetic"] + e["rotational"] + e["strain"]
        assert moving <= 1.01 * drop + 1e-12, \
            f"t={s.time:.3g}: kinetic+strain {moving:.3g} J exceeds the potential drop {drop:.3g} J"
        worst[0] = max(worst[0], s.forces.worst_overlap)
        if s.steps % 10000 == 0:
            check_pair_list(s)

    sim.run(time=duration, callback=watch, every=50)
    e = sim.energy()
    drop = e0["gravity"] - e["gravity"]
    assert drop > 0.0
    # Settled up to balls rolling freely on the floor (the linear model has no rolling
    # resistance, and local damping does not act on a force-free ball): 2D ends near
    # 0.1 % of the potential drop, 3D near 2.5 %.
    assert e["kinetic"] + e["rotational"] < 5e-2 * drop, "the pile did not settle"
    assert worst[0] < 0.3, f"overlaps reached {worst[0]:.2f} r: the stiffness choice is off"
    assert abs(e["residual_relative"]) < 1e-2
    p = sim.balls.pos
    inside = np.all((p > lo) & (p < box_hi), axis=1)
    assert inside.all(), f"balls {np.flatnonzero(~inside)[:10].tolist()} escaped the box"
    listed, touching = check_pair_list(sim)
    big = set(np.flatnonzero(sim.balls.radius == r_large).tolist())
    mixed = [(i, j) for i, j in touching if (i in big) != (j in big)]
    assert len(touching) > len(radii) // 10 and len(mixed) >= 10, \
        "the test pile has too few (large-small) contacts to mean anything"
    assert sim.rebuilds > 5


# ---------------------------------------------------------------------------------------
# 3. Dense static pile held for 1e5 steps
def test_static_pile_hold_no_creep(settled):
    """A settled pile held for 1e5 steps (local damping 0.7, as settled): no creep.

    Both dimensions run the full 1e5 steps (2D: 150 discs, 3D: 100 spheres, ~35 us/step).
    Kinetic energy decays from the settle threshold and stays down; rotational energy does
    not grow beyond the relaxation of the last strain energy (a sphere spinning about its contact normal meets no resistance in the linear
    model and may keep its spin); positions do not drift; the ledger stays closed.
    """
    sim, R_min, e_ref = settled["sim"], settled["state"]["radius"].min(), settled["e_ref"]
    p0 = sim.balls.pos.copy()
    e_start = sim.energy()
    samples = []

    def watch(s):
        e = s.energy()
        moved = np.linalg.norm(s.balls.pos - p0, axis=1)
        samples.append((e["kinetic"], e["rotational"], e["residual"], float(moved.max()),
                        float(np.quantile(moved, 0.95))))

    sim.run(steps=100_000, callback=watch, every=1000)
    ke, rot, res, disp, disp_pile = np.array(samples).T
    assert all_finite(sim)
    half = len(samples) // 2
    # A lone sphere may be left rolling on the floor (the linear model has no rolling
    # resistance, and local damping does not act on a ball without unbalanced force): one
    # at 0.6-1.3 um/s keeps 1e-16 to 5e-16 J = 4e-14 to 2e-13 e_ref, which one it is
    # depends on the round-off of the CPU (the last figure on an AMD EPYC). The pile's
    # creep is read on 95 % of the balls.
    assert ke[-1] < max(1e-3 * e_start["kinetic"], 1e-12 * e_ref), "kinetic energy did not decay"
    assert ke[half:].max() < 1e-12 * e_ref, "kinetic energy came back (creep, or an instability)"
    k0 = e_start["kinetic"] + e_start["rotational"]
    # The pile is settled to 1e-8 e_ref of kinetic energy, and its contacts still hold
    # strain energy that may turn into motion while it relaxes: chaotic detail at the
    # 1e-7 e_ref level, which a round-off change moves. Growth beyond 1e-6 e_ref is creep.
    assert (ke + rot).max() <= k0 + 1e-6 * e_ref, "kinetic energy grew"
    assert rot[-1] <= e_start["rotational"] * (1 + 1e-6) + 1e-14 * e_ref
    assert disp.max() < 0.02 * R_min, f"the pile moved {disp.max() / R_min:.3g} R during the hold"
    assert disp_pile[-1] - disp_pile[half] < 1e-6 * R_min, "creep in the second half of the hold"
    e = sim.energy()
    assert abs(e["residual_relative"]) < 5e-3
    scale = e["damping_loss"] + e["friction_loss"] + e["strain"] + e_ref
    assert abs(e["residual"] - e_start["residual"]) < 1e-6 * scale, \
        "the energy ledger drifted during the static hold"


# ---------------------------------------------------------------------------------------
# 4. dt near and beyond the critical estimate
def test_dt_near_critical_stays_bounded(settled):
    """dt = 0.9 dt_critical, friction, no damping, a dense pile kicked at 2 cm/s.

    Over 3000 steps the mechanical energy never grows (friction only removes it), kinetic
    energy ends below its initial value, nothing is NaN, and the ledger closes to 10 %
    (an unstable dt shows as energy created and dissipated by slip: residual ~ 1).
    """
    dim, state = settled["dim"], settled["state"]
    rng = np.random.default_rng(11)
    vel = rng.normal(0.0, 0.02, size=state["pos"].shape)
    model = paper_model()
    scene = scene_from(state, settled["walls"], dim, vel=vel)
    probe = gr.Simulation(scene, model)
    sim = gr.Simulation(scene, model, dt=0.9 * probe.dt_critical, local_damping=0.0)
    touching = brute_pairs(sim.balls.pos, sim.balls.radius, 0.0)
    assert len(touching) > len(sim.balls), "not a dense pile"
    e0 = sim.energy()
    E0, K0 = mechanical(e0), e0["kinetic"] + e0["rotational"]
    peak = [0.0]

    def watch(s):
        e = s.energy()
        assert all_finite(s), f"NaN/inf at step {s.steps}"
        peak[0] = max(peak[0], mechanical(e) - E0)

    sim.run(steps=3000, callback=watch, every=10)
    e = sim.energy()
    assert peak[0] <= 1e-3 * K0, f"mechanical energy grew by {peak[0]:.3g} J (K0={K0:.3g} J)"
    assert e["kinetic"] + e["rotational"] < K0
    assert abs(e["residual_relative"]) < 0.1


@DIMS
@pytest.mark.parametrize("factor", [1.1, 3.0])
def test_dt_above_critical_needs_force_dt(dim, factor):
    """dt above the critical estimate is an InputError naming dt; force_dt=True allows it."""
    scene = lattice_pile(dim, 60)
    model = paper_model()
    crit = gr.Simulation(scene, model).dt_critical
    with pytest.raises(gr.InputError, match="dt"):
        gr.Simulation(scene, model, dt=factor * crit)
    sim = gr.Simulation(scene, model, dt=factor * crit, force_dt=True)
    assert sim.dt == pytest.approx(factor * crit)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert gr.Simulation(scene, model, dt=0.9 * crit).dt == pytest.approx(0.9 * crit)


@DIMS
def test_dashpots_at_default_dt_stay_stable(dim):
    """Strong dashpots (zeta = 0.8 normal and shear, a valid input) at the default dt.

    The a-priori critical timestep must cover the dashpots: an explicit dashpot force of
    rate c/m applied with a one-step lag is itself unstable when (c/m) dt > 2, and on a
    disc's spin the shear dashpots of ~4 contacts reach that at the default dt. Such a
    mode hides: the spins flip sign every step at constant amplitude while the dashpots
    book the energy the instability creates, so the pile looks at rest. The ledger shows
    it: booked dissipation cannot exceed the energy that was there to dissipate.
    """
    scene = lattice_pile(dim, 100)
    model = paper_model(dp_nratio=0.8, dp_sratio=0.8)
    sim = gr.Simulation(scene, model)
    e0 = sim.energy()
    sim.run(time=0.1 if dim == 2 else 0.15)
    e = sim.energy()
    assert all_finite(sim)
    available = mechanical(e0) - mechanical(e)
    booked = e["dashpot_loss"] + e["friction_loss"]
    assert booked <= 1.2 * available, \
        f"dashpots booked {booked:.3g} J of dissipation, only {available:.3g} J was released"
    assert abs(e["residual_relative"]) < 0.15


# ---------------------------------------------------------------------------------------
# 5. Initial overlaps
def tight_lattice(dim, per_axis, spacing):
    """Equal balls of radius R on a cubic lattice with centre spacing ``spacing`` R."""
    axes = [np.arange(per_axis) * spacing * R + 2.0 * R] * dim
    pos = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim)
    hi = np.full(dim, (per_axis - 1) * spacing * R + 4.0 * R)
    hi[-1] *= 3.0
    return pos, hi


@DIMS
def test_moderate_initial_overlap_reported_and_bounded(dim):
    """A lattice built at spacing 1.95 R (overlap 0.05 R per neighbour pair).

    The overlaps are reported (count, max_ratio, a warning), and released without an
    explosion: kinetic energy never exceeds the initial strain energy plus the potential
    drop (no damping, so this is the ledger's bound with a 2 % allowance).
    """
    per_axis = 6 if dim == 2 else 4
    pos, hi = tight_lattice(dim, per_axis, 1.95)
    scene = gr.Scene(dim=dim)
    scene.add_balls(pos, R, density=RHO)
    scene.add_wall(gr.walls.box(np.zeros(dim), hi))
    with pytest.warns(UserWarning, match="overlapping"):
        sim = gr.Simulation(scene, paper_model())
    expected = dim * per_axis ** (dim - 1) * (per_axis - 1)
    assert sim.initial_overlaps["count"] == expected
    assert sim.initial_overlaps["max_ratio"] == pytest.approx(0.05, rel=1e-6)
    e0 = sim.energy()
    assert e0["strain"] > 0.0
    budget0 = e0["strain"] + e0["kinetic"] + e0["rotational"]
    v_cap = np.sqrt(2 * 1.5 * budget0 / sim.balls.mass.min())

    def watch(s):
        e = s.energy()
        assert all_finite(s)
        drop = max(e0["gravity"] - e["gravity"], 0.0)
        moving = e["kinetic"] + e["rotational"]
        assert moving <= 1.02 * (budget0 + drop), \
            f"t={s.time:.3g}: kinetic {moving:.3g} J > strain {budget0:.3g} J + drop {drop:.3g} J"
        assert np.linalg.norm(s.balls.vel, axis=1).max() < v_cap + np.sqrt(2 * G * hi[-1])

    sim.run(steps=3000, callback=watch, every=10)
    assert abs(sim.energy()["residual_relative"]) < 1e-2


@DIMS
@pytest.mark.parametrize("gap", [0.0, 1e-6, 1.4], ids=["coincident", "nearly", "0.6R"])
def test_extreme_initial_overlap_is_input_error(dim, gap):
    """Balls 1 and 3 placed ``gap`` R apart (overlap 2R - gap > 0.25 R): InputError naming them."""
    x = np.array([0.0, 3.0, 6.0, 3.0 + gap, 12.0]) * R
    pos = np.zeros((5, dim))
    pos[:, 0] = x
    pos[:, -1] = 0.05
    scene = gr.Scene(dim=dim)
    scene.add_balls(pos, R, density=RHO)
    with pytest.raises(gr.InputError, match=r"balls 1 and 3"):
        gr.Simulation(scene, paper_model())


@DIMS
def test_initial_wall_overlap_is_checked(dim):
    """A ball created inside a wall is a packing created too tight, like two balls.

    A ball 0.3 R into the floor (beyond max_initial_overlap=0.25) must be an InputError
    naming the ball; one 0.05 R into it must at least be warned about. (The ball would
    otherwise be launched at several m/s, silently.)
    """
    for depth, deep in ((0.3, True), (0.05, False)):
        scene = gr.Scene(dim=dim)
        p = np.full(dim, 0.05)
        p[-1] = (1.0 - depth) * R
        scene.add_balls([p], R, density=RHO)
        scene.add_wall(gr.walls.box(np.zeros(dim), np.full(dim, 0.1)))
        if deep:
            with pytest.raises(gr.InputError, match=r"\bball 0\b"):
                gr.Simulation(scene, paper_model())
        else:
            with pytest.warns(UserWarning, match="overlap"):
                gr.Simulation(scene, paper_model())


# ---------------------------------------------------------------------------------------
# Balls leaving the domain
def flyer_scene(settled, domain=None):
    """The settled pile with ball 0 added just above it, shot up and out at 3 m/s.

    Ball 0 is first so that removing it renumbers every ball of the pile (pair lists and
    shear histories must follow).
    """
    dim, state = settled["dim"], settled["state"]
    top = state["pos"][:, -1].max() + 3.0 * R
    x = state["pos"][np.argmax(state["pos"][:, -1])].copy()
    x[-1] = top
    v = vertical(dim, 3.0)
    v[0] = 0.3
    flyer = dict(pos=[x], radius=R, density=RHO, vel=[v])
    return scene_from(state, settled["walls"], dim, domain=domain, first=flyer), x, v


def test_ball_leaving_domain_error(settled):
    scene, _, _ = flyer_scene(settled)
    sim = gr.Simulation(scene, paper_model(), on_exit="error")
    with pytest.raises(gr.DomainError, match=r"balls \[0\]"):
        sim.run(time=0.2)
    assert all_finite(sim)


def test_ball_leaving_domain_removed(settled):
    """on_exit='remove': warned, recorded, ledger closed through 'removed', pile unaffected.

    A reference run in a domain large enough to keep the flyer must give the remaining
    balls the same trajectories (it flies far from the pile): wrong renumbering of the pair
    lists or of the shear histories would change the pile's forces.
    """
    dim = settled["dim"]
    scene, x0, v0 = flyer_scene(settled)
    model = paper_model()
    sim = gr.Simulation(scene, model, on_exit="remove")
    n = len(sim.balls)
    res = []

    def watch(s):
        res.append((s.steps, len(s.balls), s.energy()["residual"]))

    with pytest.warns(UserWarning, match=r"removed 1 balls.*ids \[0\]"):
        sim.run(time=0.05, callback=watch)
    assert len(sim.balls) == n - 1
    assert len(sim.removed) == 1 and sim.removed[0][1].tolist() == [0]
    t_out = sim.removed[0][0]
    assert 0.0 < t_out < 0.05
    e = sim.energy()
    m = RHO * (np.pi * R**2 if dim == 2 else 4 / 3 * np.pi * R**3)
    e_flyer = 0.5 * m * v0 @ v0 + m * G * x0[-1]
    assert e["removed"] == pytest.approx(e_flyer, rel=2e-3)
    assert abs(e["residual_relative"]) < 1e-2
    steps, count, residual = np.array(res).T
    k = int(np.argmax(count < n))                       # first step without the flyer
    jump = abs(residual[k] - residual[k - 1])
    assert jump < 2e-3 * e_flyer, f"the ledger jumped by {jump:.3g} J at the removal"
    check_pair_list(sim)

    big = (np.full(dim, -10.0), np.full(dim, 10.0))
    ref = gr.Simulation(flyer_scene(settled, domain=big)[0], model, on_exit="error")
    ref.run(steps=sim.steps)
    drift = np.abs(ref.balls.pos[1:] - sim.balls.pos).max()
    assert drift < 1e-9 * R, f"removing ball 0 changed the pile's motion by {drift / R:.3g} R"
