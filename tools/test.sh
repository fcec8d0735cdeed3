#!/usr/bin/env bash
# Sets up and runs every check flapsim has: formatting, lints, docs and the whole test suite.
# Usage: tools/test.sh            (from anywhere inside the repository)
# In CI (CI=true) GPU tests must not be skipped: FLAPSIM_REQUIRE_GPU=1 turns a missing adapter
# into a failure, and lavapipe provides the adapter.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
# Mesa warns on every adapter start when this is unset
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
if [ "${CI:-}" = "true" ]; then export FLAPSIM_REQUIRE_GPU="${FLAPSIM_REQUIRE_GPU:-1}"; fi
cargo fmt --check
cargo clippy --all-targets -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --quiet
cargo test --all-targets
echo "tools/test.sh: all checks passed"
