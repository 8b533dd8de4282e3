"""Simulation: the explicit calculation cycle of the source study's Fig. 1.

:meth:`Simulation.cycle` is the whole method in five lines: the law of motion moves the
bodies, time advances (walls move, events fire), contacts are detected, the
force-displacement law gives the contact forces, and the law of motion completes the
velocities with them. Everything else here is bookkeeping: the neighbour lists and their
history, the energy ledger, checks that stop a run before it stops meaning anything.
"""
import contextlib
import math
import numbers
import signal
import threading
import warnings

import numba
import numpy as np

from . import _vec, neighbors
from .contact.forces import ball_ball_kernel, ball_facet_kernel
from .contact.linear import LinearModel, stiffness_of
from .errors import DomainError, InputError, StabilityError
from .geometry import closest_paired
from .motion import motion_kernels
from .scene import Scene
from .timestep import critical_timestep

#: Initial overlaps above this fraction of the radius are reported with a warning (a
#: settled pile of Table 1's soft material already overlaps by a few per cent).
WARN_INITIAL_OVERLAP = 0.05

#: Below this many balls the kernels run on one thread by default.
PARALLEL_MIN_BALLS = 4000

#: The keys of :meth:`Simulation.energy`.
ENERGY_KEYS = ("kinetic", "rotational", "gravity", "strain", "friction_loss",
               "dashpot_loss", "damping_loss", "wall_work", "fixity_work", "removed",
               "residual", "residual_relative")


class Simulation:
    """Advances a :class:`~granular.scene.Scene` with a contact model in time.

    Parameters
    ----------
    scene : Scene
        Copied: the simulation owns its state, the scene can be reused.
    model : LinearModel
        The contact law (Eqs. 4-9).
    dt : float, optional
        Timestep [s]. Default: ``safety`` x :meth:`critical_timestep`. A dt above the
        critical estimate raises :class:`~granular.errors.InputError` unless ``force_dt``.
    safety : float
        Fraction of the critical timestep used when ``dt`` is None (default 0.5: about 20
        steps per ball-ball contact with the paper's parameters, energy residual ~1 %).
    skin : float, optional
        Verlet skin [m] (default 0.1 x the smallest radius).
    local_damping : float
        PFC's local damping coefficient alpha in [0, 1) (default 0).
    on_exit : {'error', 'remove'}
        What happens when a ball leaves the model domain: stop the run with
        :class:`~granular.errors.DomainError`, or remove it (recorded in :attr:`removed`
        with a warning).
    max_overlap : float
        A contact overlap beyond this fraction of the smaller radius stops the run.
    max_step : float
        A step that would move a ball further than this fraction of its radius is refused.
    max_initial_overlap : float
        Initial overlaps beyond this fraction of the smaller radius are an input error.
    threads : int, optional
        Threads for the compiled kernels. Default: 1 below :data:`PARALLEL_MIN_BALLS`
        balls (waking threads costs more than it gains there, and much more on a busy
        machine), else all of numba's threads. Results do not depend on it.

    Attributes
    ----------
    balls : Balls
        The state: ``pos``, ``vel`` (synchronised with ``pos``), ``omega``, ``force``...
    time : float [s]
    dt : float [s]
    steps : int
        Cycles run so far.
    """

    def __init__(self, scene, model, dt=None, skin=None, local_damping=0.0, safety=0.5,
                 force_dt=False, on_exit="error", max_overlap=0.5, max_step=0.5,
                 max_initial_overlap=0.25, threads=None):
        if not isinstance(scene, Scene):
            raise InputError(f"Simulation: scene must be a granular.Scene, got {type(scene).__name__}.")
        if not isinstance(model, LinearModel):
            raise InputError(f"Simulation: model must be a granular.LinearModel, got "
                             f"{type(model).__name__}.")
        if len(scene.balls) == 0:
            raise InputError("Simulation: the scene has no balls; add some with scene.add_balls().")
        if on_exit not in ("error", "remove"):
            raise InputError(f"Simulation: on_exit={on_exit!r} must be 'error' or 'remove'.")
        if not 0.0 <= float(local_damping) < 1.0:
            raise InputError(f"Simulation: local_damping={local_damping} must be in [0, 1).")
        if not 0.0 < float(safety) <= 1.0:
            raise InputError(f"Simulation: safety={safety} must be in (0, 1].")
        for name, value, low in (("max_overlap", max_overlap, 0.0), ("max_step", max_step, 0.0),
                                 ("max_initial_overlap", max_initial_overlap, None)):
            value = float(value)
            if not (math.isfinite(value) and (value > low if low is not None else value >= 0)):
                raise InputError(f"Simulation: {name}={value} must be a finite fraction of the "
                                 f"radius, {'> 0' if low is not None else '>= 0'}.")
        self.dim = scene.dim
        self.model = model
        self.law = model.params()
        self.balls = scene.balls.copy()
        self.gravity = scene.gravity.copy()
        self.rotation = scene.rotation
        self.domain = tuple(np.array(a, dtype=float) for a in scene.domain)
        self.on_exit = on_exit
        self.local_damping = float(local_damping)
        self.max_overlap = float(max_overlap)
        self.max_step = float(max_step)
        self.removed = []
        self.time = 0.0
        self.steps = 0
        self.rebuilds = 0
        self._events = []
        self._init_walls(scene.walls)
        outside = self._outside_domain()
        if outside.size:
            raise InputError(f"Simulation: balls {outside[:10].tolist()} start outside the "
                             f"model domain {self.domain}; move them or pass "
                             "Scene(domain=(lo, hi)).")

        r_min = float(self.balls.radius.min())
        self.skin = 0.1 * r_min if skin is None else float(skin)
        if not (self.skin > 0.0 and math.isfinite(self.skin)):
            raise InputError(f"Simulation: skin={skin} must be a positive length [m].")

        self.dt_critical = critical_timestep(self.balls, model, self.dim,
                                             has_walls=self.n_facets > 0,
                                             rotation=self.rotation)
        if dt is None:
            self.dt = safety * self.dt_critical
        else:
            self.dt = float(dt)
            if not (self.dt > 0.0 and math.isfinite(self.dt)):
                raise InputError(f"Simulation: dt={dt} must be a positive time [s].")
            if self.dt > self.dt_critical and not force_dt:
                raise InputError(
                    f"Simulation: dt={self.dt:.3g} s is above the critical timestep "
                    f"estimate {self.dt_critical:.3g} s; the explicit scheme would be "
                    "unstable. Use dt=None (automatic), a smaller dt, or force_dt=True.")

        if threads is None:
            threads = 1 if len(self.balls) < PARALLEL_MIN_BALLS else numba.config.NUMBA_NUM_THREADS
        if not 1 <= int(threads) <= numba.config.NUMBA_NUM_THREADS:
            raise InputError(f"Simulation: threads={threads} must be between 1 and "
                             f"{numba.config.NUMBA_NUM_THREADS} (numba's thread count).")
        self.threads = int(threads)
        self.friction = model.friction
        self.rolling = model.rolling and self.rotation
        self._ball_ball = ball_ball_kernel(self.dim, self.friction, self.rotation, self.rolling)
        self._ball_facet = ball_facet_kernel(self.dim, self.friction, self.rotation,
                                             self.rolling)
        self._gather, self._kick, self._drift = motion_kernels(self.dim, self.rotation)

        self.ledger = dict(friction_loss=0.0, dashpot_loss=0.0, damping_loss=0.0,
                           wall_work=0.0, fixity_work=0.0, removed=0.0)
        self._strain = 0.0
        self._wall_power = 0.0
        self._worst_overlap = 0.0
        self._next_step = 0.0
        self._pairs = None
        self._facet_rows = None
        with self._threads():
            self._build_neighbours()
            self.initial_overlaps = self._overlap_report(max_initial_overlap)
            # The forces of t = 0 for the first half kick, with dt = 0: a contact present
            # at t = 0 gets no shear increment and no loss is booked for a step not run.
            self._contact_forces(dt=0.0)
            self._gather(self.balls.mass, self.gravity, *self._gather_args())
        self._check_overlap()
        self._next_step = self._step_bound()   # the first step is checked like the others
        self._energy0 = self._mechanical_energy()

    # ------------------------------------------------------------------ the cycle (Fig. 1)
    def cycle(self):
        """One explicit cycle of Fig. 1 (velocity-Verlet form of PFC's centred differences)."""
        self._law_of_motion(first_half=True)   # Eqs. (11)-(14): v(t+dt/2), x(t+dt)
        self._advance_time()                   # t <- t + dt; walls move, events fire
        self._detect_contacts()                # broad phase: candidate pairs, when needed
        self._contact_forces()                 # Eqs. (1)-(10) at x(t+dt): F(t+dt)
        self._law_of_motion(first_half=False)  # Eqs. (11)-(14): v(t+dt)
        self._check_overlap()                  # refuse with the completed step kept

    def run(self, steps=None, time=None, progress=False, callback=None, every=1):
        """Run cycles: ``steps`` of them, or enough to advance by ``time`` [s].

        ``callback(sim)`` is called every ``every`` cycles (return True to stop early).
        ``progress=True`` shows a tqdm bar. Returns the number of cycles run. Ctrl-C stops
        the run after the current cycle (KeyboardInterrupt, state kept consistent).
        """
        if (steps is None) == (time is None):
            raise InputError("run: give exactly one of steps= or time= [s].")
        if time is not None:
            time = float(time)
            if not (time >= 0 and math.isfinite(time)):
                raise InputError(f"run: time={time} must be a finite duration >= 0 [s].")
            steps = int(math.ceil(time / self.dt - 1e-9))
        if isinstance(steps, (bool, np.bool_)) or not (
                isinstance(steps, numbers.Integral)
                or (isinstance(steps, numbers.Real) and float(steps).is_integer())):
            raise InputError(f"run: steps={steps!r} must be a whole number (an integer >= 0).")
        steps = int(steps)
        if steps < 0:
            raise InputError(f"run: steps={steps} must be >= 0.")
        every = max(int(every), 1)
        bar = None
        if progress:
            from tqdm.auto import tqdm
            bar = tqdm(total=steps, unit="cycle", mininterval=0.5)
        done = 0
        restore = numba.get_num_threads()
        numba.set_num_threads(self.threads)
        interrupt = _DeferredInterrupt()
        try:
            while done < steps:
                self.cycle()
                done += 1
                if bar is not None and done % 100 == 0:
                    bar.update(100)
                if callback is not None and done % every == 0 and callback(self):
                    break
                if interrupt.requested:
                    raise KeyboardInterrupt(f"stopped after a complete cycle at t = "
                                            f"{self.time:.6g} s; the state is consistent")
        finally:
            interrupt.restore()
            numba.set_num_threads(restore)
            if bar is not None:
                bar.update(done % 100)
                bar.close()
        return done

    @contextlib.contextmanager
    def _threads(self):
        restore = numba.get_num_threads()
        numba.set_num_threads(self.threads)
        try:
            yield
        finally:
            numba.set_num_threads(restore)

    def at(self, time, action):
        """Schedule ``action(sim)`` at simulated ``time`` [s] (a scene event)."""
        self._events.append((float(time), action))
        self._events.sort(key=lambda e: e[0])

    # ------------------------------------------------------------------ stages
    def _law_of_motion(self, first_half):
        b = self.balls
        if first_half:
            if self._next_step > self.max_step:
                i = int(np.argmax(np.linalg.norm(b.vel, axis=1) / b.radius))
                raise StabilityError(
                    f"t={self.time:.6g} s: the next step would move ball {i} by "
                    f"{self._next_step:.2f} of its radius (limit {self.max_step}); contacts "
                    "could be missed or tunnelled. Reduce dt (now "
                    f"{self.dt:.3g} s) or the speeds; the state is kept at this time.")
            self._kick_half()
            moved, _ = self._drift(b.pos, b.vel, b.radius, self._pos_at_build, self.dt)
            self._moved = moved
        else:
            self._gather(b.mass, self.gravity, *self._gather_args())
            self._kick_half()

    def _step_bound(self):
        """Bound on the next step's length / radius from v and F now (as the kick does)."""
        b = self.balls
        accel = np.linalg.norm(b.force, axis=1) / b.mass
        accel[b.fixed] = 0.0
        speed = np.linalg.norm(b.vel, axis=1)
        return float(np.max((speed + 0.5 * self.dt * accel) * self.dt / b.radius))

    def _kick_half(self):
        b = self.balls
        loss, work, step = self._kick(b.vel, b.angular, b.mass, b.inertia, b.radius, b.fixed,
                                      b.force, b.torque_angular, self.local_damping,
                                      0.5 * self.dt, self.dt)
        self.ledger["damping_loss"] += loss
        self.ledger["fixity_work"] += work
        self._next_step = step

    def _advance_time(self):
        self.time += self.dt
        self.steps += 1
        if self._moving:
            for w, wall in enumerate(self.walls):
                if self.wall_on[w]:
                    v = wall.velocity(self.time - self.dt)
                    self.wall_velocity[w] = v
            if self.n_facets:
                self.facets += (self.wall_velocity[self.facet_wall] * self.dt)[:, None, :]
                self._wall_moved += float(np.abs(self.wall_velocity).max()) * self.dt * math.sqrt(self.dim)
        for w, wall in enumerate(self.walls):
            if self.wall_on[w] and wall.remove_at is not None and self.time >= wall.remove_at:
                self.remove_wall(w)
        while self._events and self._events[0][0] <= self.time + 1e-12 * self.dt:
            _, action = self._events.pop(0)
            action(self)

    def _detect_contacts(self):
        if (2.0 * self._moved > self.skin or self._moved + self._wall_moved > self.skin
                or self._stale):
            self._build_neighbours()

    def _ball_ball_args(self, dt):
        """The ball-ball kernel's arguments, in its order (benchmarks call it with them)."""
        b = self.balls
        row_start, pair_j, _, _ = self._pairs
        return (b.pos, b.vel, b.angular, b.radius, b.mass, b.inertia, b.force,
                b.torque_angular, row_start, pair_j, self._shear, self._roll, self.law, dt,
                self._pair_force, self._torque_j, self._own_force, self._own_torque)

    def _contact_forces(self, dt=None):
        dt = self.dt if dt is None else dt
        b = self.balls
        strain, slip, dash, worst = self._ball_ball(*self._ball_ball_args(dt))
        power = 0.0
        if self.n_facets:
            wall_start, wall_facet = self._facet_rows
            s2, sl2, d2, power, worst2 = self._ball_facet(
                b.pos, b.vel, b.angular, b.radius, b.mass, b.inertia, b.force,
                b.torque_angular, wall_start, wall_facet,
                self.facets, self.facet_wall, self.wall_velocity, self._wall_history,
                self.law, dt, self._wall_point, self._wall_dist, self._wall_accepted,
                self._wall_force, self._wall_torque)
            strain += s2
            slip += sl2
            dash += d2
            worst = max(worst, worst2)
        self._strain = strain
        self.ledger["friction_loss"] += slip
        self.ledger["dashpot_loss"] += dash
        self.ledger["wall_work"] += 0.5 * (self._wall_power + power) * dt
        self._wall_power = power
        self._worst_overlap = worst

    def _check_overlap(self):
        worst = self._worst_overlap
        if worst > self.max_overlap:
            raise StabilityError(
                f"t={self.time:.6g} s: a contact overlap reached {worst:.2f} of the ball "
                f"radius (limit {self.max_overlap}). The contacts are too soft for these "
                "speeds or loads: raise emod/kn, lower the impact speed, or raise "
                "Simulation(max_overlap=...) if you mean it.")

    # ------------------------------------------------------------------ neighbours
    def _build_neighbours(self):
        b = self.balls
        if not np.all(np.isfinite(b.pos)) or not np.all(np.isfinite(b.vel)):
            bad = np.flatnonzero(~np.all(np.isfinite(b.pos), axis=1)
                                 | ~np.all(np.isfinite(b.vel), axis=1))
            raise StabilityError(f"t={self.time:.6g} s: balls {bad[:10].tolist()} have NaN "
                                 "or inf position or velocity; the run became unstable. "
                                 "Reduce dt or check the inputs.")
        self._handle_exits()
        if hasattr(self, "_energy0"):
            self._track_flow()
        old_pairs, old_shear = self._pairs, getattr(self, "_shear", None)
        self._pairs = neighbors.ball_pairs(b.pos, b.radius, self.skin)
        row_start, pair_j, _, _ = self._pairs
        n_pairs = pair_j.shape[0]
        dim, ang = self.dim, _vec.angular_dim(self.dim)
        self._pair_force = np.zeros((n_pairs, dim))
        rot_rows = n_pairs if self.rotation else 0
        self._torque_j = np.zeros((rot_rows, ang))
        self._own_force = np.zeros((len(b), dim))
        self._own_torque = np.zeros((len(b) if self.rotation else 0, ang))
        self._shear = np.zeros((n_pairs if self.friction else 0, dim))
        if self.friction and old_pairs is not None:
            neighbors.carry_history(old_pairs[0], old_pairs[1], old_shear,
                                    row_start, pair_j, self._shear)
        old_roll = getattr(self, "_roll", None)
        self._roll = np.zeros((n_pairs if self.rolling else 0, ang))
        if self.rolling and old_pairs is not None:
            neighbors.carry_history(old_pairs[0], old_pairs[1], old_roll,
                                    row_start, pair_j, self._roll)
        old_rows, old_hist = self._facet_rows, getattr(self, "_wall_history", None)
        self._facet_rows = neighbors.facet_candidates(b.pos, b.radius, self.skin,
                                                      self.facets, self.facet_on)
        n_cand = self._facet_rows[1].shape[0]
        self._wall_history = np.zeros((n_cand, dim + (ang if self.rolling else 0) + 1))
        if old_rows is not None and old_rows[1].shape[0]:
            neighbors.carry_history(old_rows[0], old_rows[1], old_hist,
                                    self._facet_rows[0], self._facet_rows[1],
                                    self._wall_history)
        self._wall_point = np.zeros((n_cand, dim))
        self._wall_dist = np.zeros(n_cand)
        self._wall_accepted = np.zeros(n_cand, dtype=np.int8)
        self._wall_force = np.zeros((n_cand, dim))
        self._wall_torque = np.zeros((n_cand if self.rotation else 0, ang))
        self._pos_at_build = b.pos.copy()
        self._moved = 0.0
        self._wall_moved = 0.0
        self._stale = False
        self.rebuilds += 1

    def _gather_args(self):
        b = self.balls
        _, _, other_start, other_pair = self._pairs
        return (self._own_force, self._own_torque, other_start, other_pair,
                self._facet_rows[0], self._pair_force, self._torque_j, self._wall_force,
                self._wall_torque, b.force, b.torque_angular)

    # ------------------------------------------------------------------ walls
    def _init_walls(self, walls):
        self.walls = list(walls)
        dim = self.dim
        if walls:
            self.facets = np.ascontiguousarray(np.concatenate([w.facets for w in walls]))
            self.facet_wall = np.concatenate(
                [np.full(w.n_facets, k, dtype=np.int64) for k, w in enumerate(walls)])
        else:
            self.facets = np.zeros((0, dim, dim))
            self.facet_wall = np.zeros(0, dtype=np.int64)
        self.wall_on = np.ones(len(walls), dtype=bool)
        self.facet_on = np.ones(self.facets.shape[0], dtype=np.bool_)
        self.wall_velocity = np.array([w.velocity(0.0) for w in walls]).reshape(len(walls), dim)
        self._moving = any(w.velocity_function is not None or np.any(w.velocity(0.0) != 0)
                           for w in walls)

    @property
    def n_facets(self):
        return self.facets.shape[0]

    def remove_wall(self, index):
        """Take wall ``index`` out of the scene now (e.g. pull a baffle out instantly).

        The strain energy stored in its contacts leaves with it (booked as wall work).
        """
        if not self.wall_on[index]:
            return
        self.ledger["wall_work"] -= self._wall_strain(index)
        self.wall_on[index] = False
        self.facet_on[self.facet_wall == index] = False
        self.wall_velocity[index] = 0.0
        self._stale = True

    def _wall_strain(self, index):
        """Strain energy [J] stored in the current contacts of wall ``index``."""
        rows, facet_of = self._facet_rows
        on = (self.facet_wall[facet_of] == index) & (self._wall_accepted == 1)
        if not np.any(on):
            return 0.0
        r = self.balls.radius[np.repeat(np.arange(len(self.balls)), np.diff(rows))[on]]
        kn, ks = stiffness_of(r, -np.ones_like(r), self.law, self.dim)
        delta = r - self._wall_dist[on]
        e = 0.5 * kn * delta**2
        if self.friction:
            s = self._wall_history[on, :self.dim]
            e += 0.5 * np.sum(s * s, axis=1) / ks
        if self.rolling:
            m = self._wall_history[on, self.dim:-1]
            e += 0.5 * np.sum(m * m, axis=1) / (ks * r * r)
        return float(e.sum())

    def wall_forces(self):
        """Total contact force [N] that the balls exert on each wall, shape (n_walls, dim)."""
        out = np.zeros((len(self.walls), self.dim))
        if self._facet_rows is not None and self._facet_rows[1].shape[0]:
            w = self.facet_wall[self._facet_rows[1]]
            for k in range(self.dim):
                out[:, k] = -np.bincount(w, weights=self._wall_force[:, k],
                                         minlength=len(self.walls))
        return out

    # ------------------------------------------------------------------ domain
    def _outside_domain(self):
        lo, hi = self.domain
        p = self.balls.pos
        return np.flatnonzero(np.any((p < lo) | (p > hi), axis=1))

    def _handle_exits(self):
        out = self._outside_domain()
        if out.size == 0:
            return
        if self.on_exit == "error":
            raise DomainError(
                f"t={self.time:.6g} s: balls {out[:10].tolist()} ({out.size} in all) left the "
                f"model domain {self.domain}. Enlarge Scene(domain=...), close the box, or "
                "use Simulation(on_exit='remove').")
        b = self.balls
        e = (0.5 * np.sum(b.mass[out] * np.sum(b.vel[out] ** 2, axis=1))
             + 0.5 * np.sum(b.inertia[out] * np.sum(b.angular[out] ** 2, axis=1))
             - np.sum(b.mass[out] * (b.pos[out] @ self.gravity)))
        self.ledger["removed"] += float(e)
        self.removed.append((self.time, out.copy()))
        warnings.warn(f"t={self.time:.6g} s: removed {out.size} balls that left the model "
                      f"domain (ids {out[:10].tolist()} in the numbering before removal).",
                      stacklevel=3)
        keep = np.ones(len(b), dtype=bool)
        keep[out] = False
        new_index = np.cumsum(keep) - 1
        if self._pairs is not None:
            kept = _kept_pairs(self._pairs[0], self._pairs[1], keep)
            self._roll = self._roll[kept] if self._roll.shape[0] else self._roll
            self._pairs, self._shear = _renumber(self._pairs[0], self._pairs[1], self._shear,
                                                 keep, new_index, self.friction)
            rows, self._wall_history = _renumber(self._facet_rows[0], self._facet_rows[1],
                                                 self._wall_history, keep, None, True)
            self._facet_rows = rows[:2]
        b.keep(keep)
        self._pos_at_build = self._pos_at_build[keep] if hasattr(self, "_pos_at_build") else None

    # ------------------------------------------------------------------ energy
    def _mechanical_energy(self):
        b = self.balls
        kinetic = 0.5 * float(np.sum(b.mass * np.sum(b.vel**2, axis=1)))
        rotational = 0.5 * float(np.sum(b.inertia * np.sum(b.angular**2, axis=1))) \
            if self.rotation else 0.0
        gravity = -float(np.sum(b.mass * (b.pos @ self.gravity)))
        return dict(kinetic=kinetic, rotational=rotational, gravity=gravity,
                    strain=float(self._strain))

    def energy(self):
        """The energy ledger at the current time [J], with its balance residual.

        Stored: ``kinetic``, ``rotational``, ``gravity`` (potential, zero at the origin),
        ``strain`` (contact springs). Accumulated since the start: ``friction_loss``
        (slip), ``dashpot_loss``, ``damping_loss`` (local damping), ``wall_work`` (work
        done by moving or removed walls on the balls), ``fixity_work`` (work done to hold
        fixed balls' velocities), ``removed`` (energy of balls removed from the domain).
        ``residual`` = stored now + losses - work - stored at start: zero up to the time
        discretisation error; ``residual_relative`` scales it by the energy that flowed
        (the largest of: kinetic + strain energy seen, gravity's release, losses, work).
        """
        now = self._mechanical_energy()
        e0 = self._energy0
        L = self.ledger
        stored = sum(now.values())
        losses = L["friction_loss"] + L["dashpot_loss"] + L["damping_loss"] + L["removed"]
        residual = stored + losses - L["wall_work"] - L["fixity_work"] - sum(e0.values())
        scale = max(self._track_flow(now), losses, abs(L["wall_work"]),
                    abs(L["fixity_work"]), 1e-300)
        out = dict(now)
        out.update(L)
        out["residual"] = residual
        out["residual_relative"] = residual / scale
        return out

    def _track_flow(self, now=None):
        """Largest energy in motion or springs, or released by gravity, seen so far [J].

        Sampled at every neighbour rebuild and energy() call; it scales the residual.
        """
        now = now or self._mechanical_energy()
        e0 = getattr(self, "_energy0", now)
        flow = max(now["kinetic"] + now["rotational"] + now["strain"],
                   e0["kinetic"] + e0["rotational"] + e0["strain"],
                   abs(now["gravity"] - e0["gravity"]))
        self._flow_max = max(getattr(self, "_flow_max", 0.0), flow)
        return self._flow_max

    # ------------------------------------------------------------------ reports
    def _overlap_report(self, limit):
        b = self.balls
        row_start, pair_j, _, _ = self._pairs
        owner = np.repeat(np.arange(len(b)), np.diff(row_start))
        d = np.linalg.norm(b.pos[pair_j] - b.pos[owner], axis=1)
        overlap = b.radius[owner] + b.radius[pair_j] - d
        ratio = overlap / np.minimum(b.radius[owner], b.radius[pair_j])
        touching = ratio > 0
        report = dict(count=int(touching.sum()),
                      max_ratio=float(ratio.max()) if ratio.size else 0.0)
        if ratio.size and ratio.max() > limit:
            k = int(np.argmax(ratio))
            raise InputError(
                f"Simulation: balls {owner[k]} and {pair_j[k]} start overlapping by "
                f"{ratio[k]:.2f} of the smaller radius (limit {limit}); "
                f"{int((ratio > limit).sum())} pairs exceed it. The packing was created too "
                "tight: space the balls further apart, shrink the radii, or raise "
                "max_initial_overlap if the stored energy is intended.")
        rows, facet_of = self._facet_rows
        if facet_of.size:
            ball = np.repeat(np.arange(len(b)), np.diff(rows))
            q = closest_paired(b.pos[ball], self.facets, facet_of)
            wall_ratio = 1.0 - np.linalg.norm(q - b.pos[ball], axis=1) / b.radius[ball]
            wall_ratio[~self.facet_on[facet_of]] = 0.0
            if wall_ratio.max() > limit:
                k = int(np.argmax(wall_ratio))
                w = int(self.facet_wall[facet_of[k]])
                raise InputError(
                    f"Simulation: ball {ball[k]} starts overlapping wall "
                    f"{self.walls[w].name or w} by {wall_ratio[k]:.2f} of its radius (limit "
                    f"{limit}). Move the ball away from the wall (or the wall), shrink it, or "
                    "raise max_initial_overlap if the stored energy is intended.")
            if wall_ratio.max() > WARN_INITIAL_OVERLAP:
                warnings.warn(f"Simulation: {int((wall_ratio > 0).sum())} balls start "
                              "overlapping walls, the largest by "
                              f"{wall_ratio.max():.3f} of its radius; their strain energy will "
                              "be released as motion.", stacklevel=3)
        if report["max_ratio"] > WARN_INITIAL_OVERLAP:
            warnings.warn(f"Simulation: {report['count']} ball pairs start overlapping, the "
                          f"largest by {report['max_ratio']:.3f} of the smaller radius; their "
                          "strain energy will be released as motion.", stacklevel=3)
        return report

    def critical_timestep(self, current=False):
        """Critical timestep estimate [s]: a priori (default) or from the current contacts."""
        if not current:
            return self.dt_critical
        b = self.balls
        row_start, pair_j, _, _ = self._pairs
        owner = np.repeat(np.arange(len(b)), np.diff(row_start))
        d = np.linalg.norm(b.pos[pair_j] - b.pos[owner], axis=1)
        touching = b.radius[owner] + b.radius[pair_j] - d > 0
        kn, ks = stiffness_of(b.radius[owner], b.radius[pair_j], self.law, self.dim)
        k_sum = np.zeros(len(b))
        k = (kn + (ks if self.friction else 0.0)) * touching
        np.add.at(k_sum, owner, k)
        np.add.at(k_sum, pair_j, k)
        with np.errstate(divide="ignore"):
            return float(np.sqrt(b.mass / k_sum).min())

    def __repr__(self):
        return (f"Simulation(dim={self.dim}, balls={len(self.balls)}, t={self.time:.6g} s, "
                f"dt={self.dt:.3g} s, steps={self.steps})")


class _DeferredInterrupt:
    """Ctrl-C during a run takes effect between cycles, never inside one, so an
    interrupted simulation keeps a consistent state (positions, velocities and forces of
    one instant) and can be measured, saved or continued."""

    def __init__(self):
        self.requested = False
        self._old = None
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handle)

    def _handle(self, signum, frame):
        if self.requested:                       # a second Ctrl-C: stop at once
            raise KeyboardInterrupt
        self.requested = True

    def restore(self):
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
            self._old = None


def _kept_pairs(row_start, other, keep):
    """Mask of the pairs whose two balls are both kept."""
    owner = np.repeat(np.arange(row_start.shape[0] - 1), np.diff(row_start))
    return keep[owner] & keep[other]


def _renumber(row_start, other, hist, keep, new_index, has_hist):
    """Drop removed balls from a CSR pair list and renumber it (history kept)."""
    n = row_start.shape[0] - 1
    owner = np.repeat(np.arange(n), np.diff(row_start))
    ok = keep[owner]
    if new_index is not None:
        ok &= keep[other]
    counts = np.bincount(np.cumsum(keep)[owner[ok]] - 1, minlength=int(keep.sum()))
    new_start = np.zeros(int(keep.sum()) + 1, dtype=np.int64)
    np.cumsum(counts, out=new_start[1:])
    new_other = other[ok] if new_index is None else new_index[other[ok]].astype(np.int32)
    new_hist = hist[ok] if has_hist and hist.shape[0] else hist
    return (new_start, np.ascontiguousarray(new_other, dtype=np.int32), None, None), new_hist
