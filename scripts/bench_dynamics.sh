#!/usr/bin/env bash
# Side-by-side: our rigid-body algorithms (criterion) and Pinocchio 4.0 C++ (bench/pinocchio) in
# the same session, then a table of medians and ratios ours/Pinocchio. Run from anywhere.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
cargo bench -p wbc-compiler --bench dynamics -- --warm-up-time 1 --measurement-time 4 >/dev/null
bash scripts/bench_pinocchio.sh >/dev/null
cargo bench -p wbc-compiler --bench dynamics -- --warm-up-time 1 --measurement-time 4 >/dev/null
python3 scripts/compare_dynamics.py
