"""``ObjectNavEnv``: one simulated home robot looking for "an object on a receptacle", as a
Gymnasium environment with habitat's observation keys and action order."""

from __future__ import annotations

from typing import Any, Optional, Sequence, Tuple

import gymnasium
import numpy as np
from gymnasium import spaces

from ._aprr import MAX_DEPTH_M, OBJECT_CATEGORIES, RECEPTACLE_CATEGORIES, VecCore

#: Habitat's discrete actions, in index order.
ACTIONS = ("STOP", "MOVE_FORWARD", "TURN_LEFT", "TURN_RIGHT")

_MASK_KEYS = ("object_mask", "start_receptacle_mask", "goal_receptacle_mask")


def observation_space(resolution: Sequence[int], perception: Optional[str]) -> spaces.Dict:
    """The observation space at ``resolution`` = (height, width); the goal masks and the
    target confidence only with a perception mode (``"gt"``, ``"sim-detector"``)."""
    h, w = int(resolution[0]), int(resolution[1])
    keys = {
        "rgb": spaces.Box(0, 255, (h, w, 3), np.uint8),
        "depth": spaces.Box(0.0, MAX_DEPTH_M, (h, w, 1), np.float32),
        "gps": spaces.Box(-100.0, 100.0, (2,), np.float32),
        "compass": spaces.Box(-np.pi, np.pi, (1,), np.float32),
        "objectgoal": spaces.Box(0, len(OBJECT_CATEGORIES) - 1, (1,), np.int64),
        "start_receptacle": spaces.Box(0, len(RECEPTACLE_CATEGORIES) - 1, (1,), np.int64),
        "goal_receptacle": spaces.Box(0, len(RECEPTACLE_CATEGORIES) - 1, (1,), np.int64),
    }
    if perception is not None and perception != "none":
        for key in _MASK_KEYS:
            keys[key] = spaces.Box(0, 1, (h, w, 1), np.uint8)
        keys["object_confidence"] = spaces.Box(0.0, 1.0, (1,), np.float32)
    return spaces.Dict(keys)


class ObjectNavEnv(gymnasium.Env):
    """One environment (see the package README).

    Args:
        split: ``"train"`` (endless generated episodes of stream ``seed``) or ``"val"`` (the
            fixed 400 episodes, in order).
        resolution: (height, width) of the camera frames (160, 120 by default).
        perception: ``"gt"`` (ground-truth goal masks), ``"sim-detector"`` (the simulated
            detector) or ``None`` (no masks).
        seed: the train stream's seed (``reset(seed=...)`` restarts the stream).
        episodes_file: a JSON episode file (``aprr episodes --save``) to play instead.
        privileged: put the simulator's privileged values in ``info["privileged"]`` every step
            (for reward shaping; never give them to a policy).
        rgb: render colour (the default). ``False`` skips shading, which makes the simulator
            about 2.5 times faster: ``obs["rgb"]`` is then all zeros, and depth, the masks and
            every metric are the same as with colour.

    The reward is 1.0 on a successful STOP and 0 otherwise; ``terminated`` means STOP,
    ``truncated`` the 800-step limit; ``info`` holds the episode id at the start and the
    metrics (success, oriented_success, dtg, dtg_geo, pic, spl) at the end.
    ``reset(options={"episode": k})`` plays position ``k`` of the stream next.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        split: str = "train",
        resolution: Tuple[int, int] = (160, 120),
        perception: Optional[str] = "gt",
        seed: int = 0,
        episodes_file: Optional[str] = None,
        privileged: bool = False,
        render_mode: Optional[str] = None,
        rgb: bool = True,
    ) -> None:
        if render_mode == "rgb_array" and not rgb:
            raise ValueError("render_mode='rgb_array' shows the colour frames: it needs rgb=True")
        self._core = VecCore(
            1,
            split,
            (int(resolution[0]), int(resolution[1])),
            perception,
            int(seed),
            episodes_file,
            1,
            privileged,
            batched=False,
            autoreset=False,
            rgb=rgb,
        )
        self.render_mode = render_mode
        self.observation_space = observation_space(resolution, perception)
        self.action_space = spaces.Discrete(len(ACTIONS))
        self._last: Optional[dict] = None

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict] = None
    ) -> Tuple[dict, dict]:
        super().reset(seed=seed)
        episode = (options or {}).get("episode")
        obs, infos = self._core.reset(seed, episode)
        self._last = obs
        return obs, infos[0]

    def step(self, action: Any) -> Tuple[dict, float, bool, bool, dict]:
        actions = np.asarray(action, dtype=np.int64).reshape(-1)
        obs, reward, terminated, truncated, infos = self._core.step(actions)
        self._last = obs
        return obs, float(reward[0]), bool(terminated[0]), bool(truncated[0]), infos[0]

    def render(self) -> Optional[np.ndarray]:
        """The last RGB frame (``render_mode="rgb_array"``)."""
        if self.render_mode == "rgb_array" and self._last is not None:
            return self._last["rgb"]
        return None
