#!/usr/bin/env bash
# The README's demo command: provisions what is missing, builds in release and runs the demo.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
cargo run --release --quiet --example dynamics_demo
