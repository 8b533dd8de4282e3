"""The options of a Simulation, checked before anything is built or compiled."""
import math

from .contact.law import ContactLaw
from .errors import InputError
from .scene import Scene
from .sleep import Deactivation


def check_options(scene, model, on_exit, local_damping, safety, max_overlap, max_step,
                   max_initial_overlap):
    if not isinstance(scene, Scene):
        raise InputError(f"Simulation: scene must be a granular.Scene, got {type(scene).__name__}.")
    if not isinstance(model, ContactLaw):
        raise InputError(f"Simulation: model must be a contact law such as "
                         f"granular.LinearModel, got {type(model).__name__}.")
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


def skin_for(skin, balls):
    skin = 0.1 * float(balls.radius.min()) if skin is None else float(skin)
    if not (skin > 0.0 and math.isfinite(skin)):
        raise InputError(f"Simulation: skin={skin} must be a positive length [m].")
    return skin


def timestep_for(dt, safety, dt_critical, force_dt):
    if dt is None:
        return safety * dt_critical
    dt = float(dt)
    if not (dt > 0.0 and math.isfinite(dt)):
        raise InputError(f"Simulation: dt={dt} must be a positive time [s].")
    if dt > dt_critical and not force_dt:
        raise InputError(
            f"Simulation: dt={dt:.3g} s is above the critical timestep "
            f"estimate {dt_critical:.3g} s; the explicit scheme would be "
            "unstable. Use dt=None (automatic), a smaller dt, or force_dt=True.")
    return dt


def check_deactivation(deactivation, clumps=0):
    """None (off), True (the default rule) or a :class:`~granular.sleep.Deactivation`."""
    if deactivation is None or deactivation is False:
        return None
    if clumps:
        raise InputError("Simulation: deactivation does not yet know clumps and clusters "
                         f"(the scene has {clumps}); run this scene with deactivation=None.")
    if deactivation is True:
        return Deactivation()
    if not isinstance(deactivation, Deactivation):
        raise InputError(f"Simulation: deactivation={deactivation!r} must be None, True or "
                         "granular.sleep.Deactivation(speed=..., after=...).")
    return deactivation
