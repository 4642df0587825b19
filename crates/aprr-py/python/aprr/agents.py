"""Agents: the habitat-lab style protocol (``reset()``, ``act(observations) -> action``) and
the built-in agents as Python agents, to compare against or to use as a teacher. They act on
``ObjectNavEnv`` observations with a perception mode (the goal masks)."""

from __future__ import annotations

from typing import Optional, Protocol

from ._aprr import BuiltinAgent


class Agent(Protocol):
    """What ``aprr.evaluate`` runs: ``reset()`` at an episode's start, then ``act`` every step
    returning an action index (0 STOP, 1 MOVE_FORWARD, 2 TURN_LEFT, 3 TURN_RIGHT)."""

    def reset(self) -> None: ...

    def act(self, observations: dict) -> int: ...


class _Builtin:
    def __init__(self, kind: str, checkpoint: Optional[str] = None) -> None:
        self._builtin = BuiltinAgent(kind, checkpoint)

    def reset(self) -> None:
        self._builtin.reset()

    def act(self, observations: dict) -> int:
        return self._builtin.act(observations)


class RuleStar(_Builtin):
    """Rule*, the refined home-robot heuristic (the paper's strongest rule-based agent)."""

    def __init__(self) -> None:
        super().__init__("rule")


class FBE(_Builtin):
    """Frontier-based exploration."""

    def __init__(self) -> None:
        super().__init__("fbe")


class RLStar(_Builtin):
    """RL*, the learned policy (``checkpoint``: the shipped ``models/rl_star.safetensors`` of
    the repository, relative to the working directory)."""

    def __init__(self, checkpoint: str = "models/rl_star.safetensors") -> None:
        super().__init__("rl", checkpoint)


class APRR(_Builtin):
    """APRR's exploration (the paper's method without its last mile): the learned policy and
    Rule* mixed by the Decision Net, actions sampled from A_final as ``aprr eval --agent aprr``
    does (``checkpoint``: the shipped ``models/aprr_explore.safetensors`` of the repository,
    relative to the working directory)."""

    def __init__(self, checkpoint: str = "models/aprr_explore.safetensors") -> None:
        super().__init__("aprr", checkpoint)
