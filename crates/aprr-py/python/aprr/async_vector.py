"""``AsyncVecObjectNavEnv``: EnvPool's asynchronous mode. ``num_envs`` environments step in
Rust worker threads without a batch barrier; ``recv`` returns the first ``batch_size`` of them to
finish, with their ids, and ``send`` hands actions back to exactly those. A synchronous batch
(``VecObjectNavEnv.step``) waits for its slowest environment on every step; here a slow home
holds back only itself, so with ``batch_size < num_envs`` the workers never idle.

    env = aprr.AsyncVecObjectNavEnv(16, batch_size=8, split="train")
    obs, info = env.reset(seed=0)
    for _ in range(1000):
        actions = policy(obs)                      # one action per row of the batch
        obs, reward, terminated, truncated, info = env.step(actions, info["env_id"])

Each environment's observations depend only on its own actions (the same as environment ``i``
of a ``VecObjectNavEnv`` of the same size given the same actions), never on the timing; which
environments make up a batch does, so a policy's rollout is reproducible per environment, not
per batch. A finished episode resets on that environment's next ``send`` (its action ignored),
as in ``VecObjectNavEnv``."""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Tuple

import numpy as np
from gymnasium import spaces
from gymnasium.vector.utils import batch_space

from ._aprr import AsyncCore
from .env import ACTIONS, observation_space


class AsyncVecObjectNavEnv:
    """``num_envs`` environments returned ``batch_size`` at a time (default: all, which is a
    synchronous batch without the per-step order); other arguments as ``VecObjectNavEnv``.
    ``info["env_id"]`` names the environment of each row."""

    def __init__(
        self,
        num_envs: int,
        batch_size: Optional[int] = None,
        split: str = "train",
        resolution: Tuple[int, int] = (160, 120),
        perception: Optional[str] = "gt",
        seed: int = 0,
        episodes_file: Optional[str] = None,
        threads: Optional[int] = None,
        privileged: bool = False,
        rgb: bool = True,
    ) -> None:
        self.num_envs = int(num_envs)
        self.batch_size = self.num_envs if batch_size is None else int(batch_size)
        self._core = AsyncCore(
            self.num_envs,
            self.batch_size,
            split,
            (int(resolution[0]), int(resolution[1])),
            perception,
            int(seed),
            episodes_file,
            threads,
            privileged,
            rgb=rgb,
        )
        self.single_observation_space = observation_space(resolution, perception)
        self.single_action_space = spaces.Discrete(len(ACTIONS))
        self.observation_space = batch_space(self.single_observation_space, self.batch_size)
        self.action_space = batch_space(self.single_action_space, self.batch_size)

    def async_reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None) -> None:
        """Starts a new episode in every environment (after their running steps); ``recv``
        returns the first observations. ``options={"episode": k}``: environment ``i`` plays
        position ``k + i`` first."""
        self._core.async_reset(seed, (options or {}).get("episode"))

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict] = None
    ) -> Tuple[dict, dict]:
        """``async_reset`` then ``recv``: the first ``batch_size`` environments' observations."""
        self.async_reset(seed=seed, options=options)
        obs, _, _, _, info = self.recv()
        return obs, info

    def send(self, actions: Any, env_id: Any) -> None:
        """Hands ``actions[k]`` to environment ``env_id[k]`` and returns at once."""
        self._core.send(
            np.asarray(actions, dtype=np.int64).reshape(-1),
            np.asarray(env_id, dtype=np.int64).reshape(-1),
        )

    def recv(self) -> Tuple[dict, np.ndarray, np.ndarray, np.ndarray, dict]:
        """Waits for ``batch_size`` environments and returns ``(obs, reward, terminated,
        truncated, info)`` for them; ``info["env_id"]`` says which."""
        (obs, reward, terminated, truncated, infos), env_id = self._core.recv()
        info = _batched(infos)
        info["env_id"] = env_id
        return obs, reward, terminated, truncated, info

    def step(self, actions: Any, env_id: Any) -> Tuple[dict, np.ndarray, np.ndarray, np.ndarray, dict]:
        """``send`` then ``recv``."""
        self.send(actions, env_id)
        return self.recv()

    def close(self) -> None:
        """Stops the workers (also done when the object is collected)."""
        self._core = None


def _batched(infos: List[Dict[str, Any]]) -> dict:
    """Gymnasium's vector layout: each key an array over the batch, with a mask ``_key`` of
    the rows that have it."""
    n = len(infos)
    out: dict = {}
    for key in sorted({k for info in infos for k in info}):
        rows = [i for i, info in enumerate(infos) if key in info]
        mask = np.zeros(n, dtype=bool)
        mask[rows] = True
        first = infos[rows[0]][key]
        if isinstance(first, dict):
            out[key] = _batched([info.get(key, {}) for info in infos])
        else:
            scalar = type(first) in (int, float, bool) or isinstance(first, np.number)
            values = np.zeros(n, dtype=type(first)) if scalar else np.full(n, None, dtype=object)
            for i in rows:
                values[i] = infos[i][key]
            out[key] = values
        out[f"_{key}"] = mask
    return out
