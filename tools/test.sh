#!/usr/bin/env bash
# Sets up and runs every check flapsim has: formatting, lints, docs, the whole test suite and
# the Python package's (built from the checkout, tested with pytest).
# Usage: tools/test.sh            (from anywhere inside the repository)
# In CI (CI=true) GPU tests must not be skipped: FLAPSIM_REQUIRE_GPU=1 turns a missing adapter
# into a failure, and lavapipe provides the adapter.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
# Mesa warns on every adapter start when this is unset
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
if [ "${CI:-}" = "true" ]; then export FLAPSIM_REQUIRE_GPU="${FLAPSIM_REQUIRE_GPU:-1}"; fi
# the Python crate's build script (PyO3) finds the interpreter here
export PYO3_PYTHON="$PWD/.venv/bin/python"
cargo fmt --all --check
cargo clippy --workspace --all-targets -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --quiet
cargo test --all-targets
# The Python package (python/): the wheel built from this checkout by maturin with Cargo's dev
# profile (so the library the tests built is reused), installed into .venv, then its pytest
# suite against the command line the tests built.
PATH="$PWD/.venv/bin:$PATH" MATURIN_PEP517_ARGS="--profile dev --strip" \
  .venv/bin/pip install --quiet --disable-pip-version-check --no-build-isolation --no-deps \
  --force-reinstall ./python
FLAPSIM_CLI="$PWD/target/debug/flapsim" .venv/bin/python -m pytest -q python/tests
echo "tools/test.sh: all checks passed"
