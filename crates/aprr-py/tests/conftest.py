"""Shared fixtures: the repository root (the shipped models, the CLI binary)."""

import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture
def aprr_binary() -> pathlib.Path:
    """The CLI binary built by `cargo build` / `cargo test` (APRR_BIN overrides)."""
    if "APRR_BIN" in os.environ:
        return pathlib.Path(os.environ["APRR_BIN"])
    for profile in ("debug", "release"):
        p = ROOT / "target" / profile / "aprr"
        if p.exists():
            return p
    pytest.fail("no aprr binary: run `cargo build --bin aprr` first (or set APRR_BIN)")
