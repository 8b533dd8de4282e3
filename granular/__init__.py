"""granular: the discrete element method for granular flow, readable and fast.

One dimension-generic DEM engine (2D discs, 3D spheres) following the explicit cycle of
PFC, as described in You, Liu & Shi, *Research on the granular flow based on discrete
element method* (the source study; its equation numbers are cited throughout).

>>> import granular as gr
>>> scene = gr.Scene(dim=2)
>>> _ = scene.add_balls([[0.5, 0.05]], radius=0.01, density=1600.0)
>>> _ = scene.add_wall(gr.walls.box((0.0, 0.0), (1.0, 1.0)))
>>> sim = gr.Simulation(scene, gr.LinearModel(emod=1e6, kratio=1.0, fric=0.35))
>>> _ = sim.run(time=0.2)
>>> abs(sim.energy()["residual_relative"]) < 1e-2
True
"""
from . import io, walls
from .clumps import ClumpTemplate
from .contact.bond import ParallelBond
from .contact.hertz import HertzModel
from .contact.linear import LinearModel
from .cycle import Simulation
from .errors import DomainError, GranularError, InputError, StabilityError
from .restart import RestartError, load
from .scene import Balls, Scene
from .sleep import Deactivation
from .timestep import contact_duration, critical_timestep, restitution
from .walls import Wall

__version__ = "0.1.0"

__all__ = ["Scene", "Balls", "ClumpTemplate", "Simulation", "LinearModel", "HertzModel",
           "ParallelBond",
           "Wall", "walls", "Deactivation",
           "critical_timestep", "contact_duration", "restitution",
           "load", "GranularError", "InputError", "StabilityError", "DomainError",
           "RestartError", "__version__"]
