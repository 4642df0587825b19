"""``python -m aprr.bench``: steps/s of ``VecObjectNavEnv`` from Python beside ``aprr bench
sim`` (the Rust simulator alone) at the same resolution and thread count, in one run.

Both take random moves (no STOP) without perception on the val list's episodes, 800 steps each
(``--episode-steps 800``; the Python side resets at the 800-step limit). Environment ``g`` of
``n`` plays positions ``g, g + n, ...`` on both sides, so for the same steps in all both step the
same episodes whatever the thread and environment counts (each home renders at its own cost).
The Rust side
runs twice: as ``aprr bench sim`` does by default (one environment per thread: the issue's
yardstick) and with ``--envs-per-thread N/T``, each thread stepping as many environments in turn
as the vector env's threads do, so that the second ratio is the cost of the binding alone (the
first also holds what stepping several environments per thread costs the caches). With
``--repeat R`` the sides alternate R times (Rust, Rust with N/T, Python, ...), so a shared
machine's drift falls on all; each round's ratios are printed and their medians are the result.

The Python side runs twice too: ``VecObjectNavEnv.step`` (a synchronous batch: every step waits
for the batch's slowest environment) and ``AsyncVecObjectNavEnv`` with ``--batch-size B``
(default N/2; EnvPool's asynchronous mode: ``recv`` returns the first B environments to finish,
``send`` gives them their actions), whose ``ratio_async`` is the one without the barrier."""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import time

import numpy as np

from .async_vector import AsyncVecObjectNavEnv
from .vector import VecObjectNavEnv


def python_steps_per_s(threads: int, envs: int, steps: int, resolution: tuple) -> float:
    env = VecObjectNavEnv(envs, split="val", resolution=resolution, perception=None, threads=threads)
    rng = np.random.default_rng(0)
    moves = np.array([1, 1, 2, 3], dtype=np.int64)
    env.reset(seed=0)
    batches = max(1, steps // envs)
    start = time.perf_counter()
    for _ in range(batches):
        env.step(moves[rng.integers(0, 4, envs)])
    return batches * envs / (time.perf_counter() - start)


def python_async_steps_per_s(threads: int, envs: int, batch: int, steps: int,
                             resolution: tuple) -> float:
    env = AsyncVecObjectNavEnv(envs, batch_size=batch, split="val", resolution=resolution,
                               perception=None, threads=threads)
    rng = np.random.default_rng(0)
    moves = np.array([1, 1, 2, 3], dtype=np.int64)
    _, info = env.reset(seed=0)
    batches = max(1, steps // batch)
    start = time.perf_counter()
    for _ in range(batches):
        _, _, _, _, info = env.step(moves[rng.integers(0, 4, batch)], info["env_id"])
    return batches * batch / (time.perf_counter() - start)


def rust_steps_per_s(binary: str, threads: int, steps: int, resolution: tuple,
                     envs_per_thread: int = 1) -> float:
    out = subprocess.run(
        [binary, "bench", "sim", "--threads", str(threads), "--steps", str(steps // threads),
         "--envs-per-thread", str(envs_per_thread),
         "--episode-steps", "800", "--resolution", f"{resolution[0]}x{resolution[1]}", "--json"],
        check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])["steps_per_s"]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--envs", type=int, default=8, help="environments of the vector env")
    p.add_argument("--batch-size", type=int, default=0,
                   help="rows per recv of the asynchronous env (default: envs / 2)")
    p.add_argument("--steps", type=int, default=20000, help="steps in all, per side")
    p.add_argument("--resolution", default="160x120", help="HEIGHTxWIDTH")
    p.add_argument("--repeat", type=int, default=3, help="rounds of runs, alternating")
    p.add_argument("--aprr", default=shutil.which("aprr") or "target/release/aprr",
                   help="the aprr binary for the Rust side")
    a = p.parse_args()
    res = tuple(int(v) for v in a.resolution.split("x"))
    per_thread = max(1, -(-a.envs // a.threads))
    batch = a.batch_size or max(1, a.envs // 2)
    rounds = []
    for _ in range(max(1, a.repeat)):
        rust = rust_steps_per_s(a.aprr, a.threads, a.steps, res)
        rust_n = rust_steps_per_s(a.aprr, a.threads, a.steps, res, per_thread)
        py = python_steps_per_s(a.threads, a.envs, a.steps, res)
        py_async = python_async_steps_per_s(a.threads, a.envs, batch, a.steps, res)
        rounds.append((rust, rust_n, py, py_async))
        print(json.dumps({"rust_steps_per_s": round(rust, 1),
                          "rust_same_envs_steps_per_s": round(rust_n, 1),
                          "python_steps_per_s": round(py, 1),
                          "python_async_steps_per_s": round(py_async, 1),
                          "ratio": round(py / rust, 3), "ratio_same_envs": round(py / rust_n, 3),
                          "ratio_async": round(py_async / rust, 3)}),
              flush=True)
    med = statistics.median
    print(json.dumps({"resolution": a.resolution, "threads": a.threads, "envs": a.envs,
                      "async_batch_size": batch,
                      "rust_envs_per_thread": per_thread, "rounds": len(rounds),
                      "median_rust_steps_per_s": round(med(r[0] for r in rounds), 1),
                      "median_rust_same_envs_steps_per_s": round(med(r[1] for r in rounds), 1),
                      "median_python_steps_per_s": round(med(r[2] for r in rounds), 1),
                      "median_python_async_steps_per_s": round(med(r[3] for r in rounds), 1),
                      "median_ratio": round(med(r[2] / r[0] for r in rounds), 3),
                      "median_ratio_same_envs": round(med(r[2] / r[1] for r in rounds), 3),
                      "median_ratio_async": round(med(r[3] / r[0] for r in rounds), 3)}))


if __name__ == "__main__":
    main()
