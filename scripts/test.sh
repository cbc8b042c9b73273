#!/usr/bin/env bash
# The README's test command: provisions what is missing (scripts/setup.sh), then runs every test
# of the workspace in the optimised test profile.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
cargo test --workspace --all-targets "$@"
