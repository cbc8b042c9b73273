#!/usr/bin/env bash
# Side-by-side control tick: TSID 1.10 (C++, bench/tsid) and ours (examples/tick_profile), run
# alternately in the same session so both see the same machine load.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
cargo build --release --quiet --example tick_profile
for round in 1 2; do
    echo "round $round"
    bash scripts/bench_tsid.sh --ticks 5000 2>/dev/null | grep -E "^tsid (talos|g1) (base|torso_bounds) "
    "${CARGO_TARGET_DIR:-target}/release/examples/tick_profile"
done
