"""``VecObjectNavEnv``: N environments stepped in Rust threads with the GIL released; the
observations come back as one batch of numpy arrays (a ``gymnasium.vector.VectorEnv``)."""

from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ._aprr import VecCore
from .env import ACTIONS, observation_space


class VecObjectNavEnv(VectorEnv):
    """``num_envs`` environments (arguments as ``ObjectNavEnv``; ``threads`` Rust threads,
    by default as many as the environments or the cores). Environment ``i`` plays positions
    ``i, i + N, i + 2N, ...`` of its stream, so on ``val`` the batch covers the 400 episodes
    without repeats. Finished environments reset on the next ``step`` (Gymnasium's next-step
    autoreset: that step's action is ignored)."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int,
        split: str = "train",
        resolution: Tuple[int, int] = (160, 120),
        perception: Optional[str] = "gt",
        seed: int = 0,
        episodes_file: Optional[str] = None,
        threads: Optional[int] = None,
        privileged: bool = False,
        rgb: bool = True,
    ) -> None:
        self._core = VecCore(
            int(num_envs),
            split,
            (int(resolution[0]), int(resolution[1])),
            perception,
            int(seed),
            episodes_file,
            threads,
            privileged,
            batched=True,
            autoreset=True,
            rgb=rgb,
        )
        self.num_envs = int(num_envs)
        self.single_observation_space = observation_space(resolution, perception)
        self.single_action_space = spaces.Discrete(len(ACTIONS))
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict] = None
    ) -> Tuple[dict, dict]:
        episode = (options or {}).get("episode")
        obs, infos = self._core.reset(seed, episode)
        return obs, self._batched(infos)

    def step(self, actions: Any) -> Tuple[dict, np.ndarray, np.ndarray, np.ndarray, dict]:
        actions = np.asarray(actions, dtype=np.int64).reshape(-1)
        obs, reward, terminated, truncated, infos = self._core.step(actions)
        return obs, reward, terminated, truncated, self._batched(infos)

    def _batched(self, infos: list) -> dict:
        out: dict = {}
        for i, info in enumerate(infos):
            if info:
                out = self._add_info(out, info, i)
        return out
