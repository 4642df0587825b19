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
# The test profile (optimised, like `cargo test`'s) shares its compiled dependencies.
"$venv/bin/maturin" build -q -m crates/aprr-py/Cargo.toml --profile test --out target/wheels
"$venv/bin/pip" install -q --force-reinstall --no-deps target/wheels/aprr-*.whl
cargo build -q --bin aprr
APRR_BIN=target/debug/aprr "$venv/bin/python" -m pytest -q crates/aprr-py/tests
