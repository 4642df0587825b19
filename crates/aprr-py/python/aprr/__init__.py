"""aprr in Python: the built-in ObjectNav benchmark of APRR ("Active Perception Meets
Rule-Guided RL") as a Gymnasium environment, a vectorised environment stepping in Rust threads (also in EnvPool's
asynchronous mode),
the built-in agents (Rule*, FBE, RL*, APRR) and the evaluator of ``aprr eval``.

    import gymnasium, aprr
    env = gymnasium.make("aprr/ObjectNav-v0", split="train", perception="gt")
"""

import gymnasium

from . import agents
from ._aprr import MAX_DEPTH_M, OBJECT_CATEGORIES, RECEPTACLE_CATEGORIES, __version__
from .async_vector import AsyncVecObjectNavEnv
from .env import ACTIONS, ObjectNavEnv, observation_space
from .evaluation import evaluate
from .vector import VecObjectNavEnv

__all__ = [
    "ACTIONS",
    "AsyncVecObjectNavEnv",
    "MAX_DEPTH_M",
    "OBJECT_CATEGORIES",
    "RECEPTACLE_CATEGORIES",
    "ObjectNavEnv",
    "VecObjectNavEnv",
    "__version__",
    "agents",
    "evaluate",
    "observation_space",
]

if "aprr/ObjectNav-v0" not in gymnasium.registry:
    gymnasium.register(id="aprr/ObjectNav-v0", entry_point="aprr.env:ObjectNavEnv")
