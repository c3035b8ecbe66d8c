"""reference: a readable rigid-body simulator, written next to the lecture's slides.

    import reference as rb
    scene = rb.load_scene("scene.toml")
    traj = rb.simulate(scene, integrator="rk4", dt=1e-3)
"""

from .bodies import Model
from .integrators import INTEGRATORS
from .scene import RestingSpeedWarning, Scene, SceneError, load_scene
from .simulate import SimulationError, build_pipeline, simulate
from .state import State
from .trajectory import Event, Trajectory

__version__ = "0.1.0"

__all__ = [
    "Event",
    "INTEGRATORS",
    "Model",
    "RestingSpeedWarning",
    "Scene",
    "SceneError",
    "SimulationError",
    "State",
    "Trajectory",
    "build_pipeline",
    "load_scene",
    "simulate",
]
