#!/usr/bin/env bash
# The Python package's tests: builds the wheel of crates/aprr-py (maturin) into a fresh virtual
# environment under target/, installs it, and runs its pytest suite (which also runs the CLI,
# target/debug/aprr, to compare evaluations). Needs python3 with venv and pip.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/py-venv
python3 -m venv "$venv"
"$venv/bin/pip" install -q "maturin>=1.7,<2" "numpy>=1.21" "gymnasium>=1.0" "pytest>=7"
rm -rf target/wheels
# The dev profile, which `cargo test` uses too (Cargo.toml): the wheel reuses most of the test
# build instead of a release build of its own; the code is the same as pip's release build
# (maturin's `--profile test` would build the library as a test harness).
"$venv/bin/maturin" build -q --profile dev -m crates/aprr-py/Cargo.toml --out target/wheels
"$venv/bin/pip" install -q --force-reinstall --no-deps target/wheels/aprr-*.whl
# The CLI the tests compare with: `cargo test`'s build when there is one.
bin=target/debug/aprr
[ -x "$bin" ] || cargo build -q --bin aprr
APRR_BIN=$bin "$venv/bin/python" -m pytest -q crates/aprr-py/tests
