"""Type stubs of the native module ``aprr._aprr`` (the Rust side of the package)."""

from typing import List, Optional, Sequence, Tuple

import numpy as np

__version__: str
OBJECT_CATEGORIES: List[str]
RECEPTACLE_CATEGORIES: List[str]
MAX_DEPTH_M: float

class VecCore:
    def __init__(
        self,
        num_envs: int,
        split: str,
        resolution: Tuple[int, int],
        perception: Optional[str],
        seed: int,
        episodes_file: Optional[str] = None,
        threads: Optional[int] = None,
        privileged: bool = False,
        batched: bool = True,
        autoreset: bool = True,
        rgb: bool = True,
    ) -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def episode_count(self) -> Optional[int]: ...
    def reset(
        self, seed: Optional[int] = None, episode: Optional[int] = None
    ) -> Tuple[dict, List[dict]]: ...
    def step(
        self, actions: np.ndarray
    ) -> Tuple[dict, np.ndarray, np.ndarray, np.ndarray, List[dict]]: ...

class AsyncCore:
    def __init__(
        self,
        num_envs: int,
        batch_size: int,
        split: str,
        resolution: Tuple[int, int],
        perception: Optional[str],
        seed: int,
        episodes_file: Optional[str] = None,
        threads: Optional[int] = None,
        privileged: bool = False,
        rgb: bool = True,
    ) -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def batch_size(self) -> int: ...
    def async_reset(self, seed: Optional[int] = None, episode: Optional[int] = None) -> None: ...
    def send(self, actions: np.ndarray, env_ids: np.ndarray) -> None: ...
    def recv(
        self,
    ) -> Tuple[Tuple[dict, np.ndarray, np.ndarray, np.ndarray, List[dict]], np.ndarray]: ...

class BuiltinAgent:
    def __init__(self, kind: str, checkpoint: Optional[str] = None) -> None: ...
    @property
    def kind(self) -> str: ...
    @property
    def checkpoint(self) -> str: ...
    def reset(self) -> None: ...
    def act(self, observations: dict) -> int: ...

def evaluate(
    agent: object,
    split: str,
    perception: str,
    out: str,
    first: Optional[int] = None,
    ids: Optional[Sequence[int]] = None,
    threads: int = 1,
    force_new: bool = False,
) -> str: ...
