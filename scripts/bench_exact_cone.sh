#!/usr/bin/env bash
# The exact-cone tick beside the pyramid tick and clarabel's, TALOS and G1 standing, one process,
# alternating blocks (examples/exact_cone_tick.rs).
#
#   scripts/bench_exact_cone.sh [--rounds R] [--ticks N] [--block B]
#
# Environment: BENCH_CPU=N pins the run to one CPU with taskset.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh >&2
cargo build --release --quiet --example exact_cone_tick
RUN=()
if [[ -n "${BENCH_CPU:-}" ]]; then RUN=(taskset -c "$BENCH_CPU"); fi
echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git rev-parse --short HEAD 2>/dev/null || echo '?'), $(getconf _NPROCESSORS_ONLN) CPUs"
"${RUN[@]}" "${CARGO_TARGET_DIR:-target}/release/examples/exact_cone_tick" "$@"
