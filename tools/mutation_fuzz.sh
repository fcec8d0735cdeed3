#!/usr/bin/env bash
# A longer run of the parser mutation test (tests/parser_mutations.rs): N mutants per shipped
# file (default 50000; the suite runs 2000), every one through its parser, none may panic.
# Usage: tools/mutation_fuzz.sh [N]
set -euo pipefail
cd "$(dirname "$0")/.."
FLAPSIM_MUTATION_CASES="${1:-50000}" cargo test --release --test parser_mutations -- --nocapture
