"""Simulated bimanual pinch grasps: dm_control tasks, objects, perturbations, videos.

``load(name, seed=None, **task_kwargs)`` builds a registered task (:data:`ALL_TASKS`);
``make_env(cfg)`` builds the one a composed Hydra config selects. Submodules:
``open_loop`` (the reference roll-and-lift), ``video`` (scene and side-by-side frames, H.264
files), ``gym_env`` (the tasks as Gymnasium ids), ``view`` (``python -m tactile_lfd.sim.view
TASK``: the interactive viewer).
"""

from tactile_lfd.sim.objects import OBJECTS, UNSEEN_OBJECTS, ObjectSpec, resolve_object
from tactile_lfd.sim.perturbations import DIRECTIONS, Push
from tactile_lfd.sim.physics import Physics
from tactile_lfd.sim.pinch_grasp import MODALITIES, Outcome, PinchGrasp
from tactile_lfd.sim.registry import ALL_TASKS, SUITE, load, make_env

__all__ = [
    "ALL_TASKS",
    "DIRECTIONS",
    "MODALITIES",
    "OBJECTS",
    "SUITE",
    "UNSEEN_OBJECTS",
    "ObjectSpec",
    "Outcome",
    "Physics",
    "PinchGrasp",
    "Push",
    "load",
    "make_env",
    "resolve_object",
]
