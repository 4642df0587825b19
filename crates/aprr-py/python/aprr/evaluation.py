"""``evaluate``: the evaluator of ``aprr eval`` with any agent."""

from __future__ import annotations

import json
import os
from typing import Iterable, Optional, Union

from . import _aprr


def evaluate(
    agent: object,
    split: str = "val",
    episodes: Union[None, int, Iterable[int]] = None,
    perception: str = "gt",
    out: Union[str, "os.PathLike[str]"] = "runs/python",
    threads: int = 1,
    force_new: bool = False,
) -> dict:
    """Runs ``agent`` on ``split`` (``episodes``: all 400 of val, the first N, or a list of
    episode ids; train needs a number) with ``perception`` (``"gt"`` or ``"sim-detector"``),
    writing ``out/episodes.jsonl``, ``summary.json``, ``report.md`` and ``run.json`` exactly as
    ``aprr eval`` does; a second call on the same ``out`` resumes. Returns the summary.

    A built-in agent (``aprr.agents.RuleStar()``, ...) runs in Rust, ``threads`` episodes at a
    time, and gives the same episodes.jsonl as the CLI; a Python agent runs on one thread."""
    first, ids = None, None
    if isinstance(episodes, int):
        first = episodes
    elif episodes is not None:
        ids = [int(e) for e in episodes]
    target = getattr(agent, "_builtin", agent)
    summary = _aprr.evaluate(
        target, split, perception, os.fspath(out), first, ids, int(threads), bool(force_new)
    )
    return json.loads(summary)
