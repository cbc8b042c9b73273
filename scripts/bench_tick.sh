#!/usr/bin/env bash
# Side-by-side control tick: ours (examples/talos_tick.toml, g1_tick.toml) and TSID 1.10 in C++
# (bench/tsid/bench.cpp) in ONE process, alternating blocks of ticks, several rounds; then the
# instruction count of our tick under callgrind (noise-free, for before/after comparisons).
#
#   scripts/bench_tick.sh [--rounds R] [--ticks N] [--block B] [--callgrind-ticks T] [--no-callgrind]
#
#   --rounds R           rounds, default 7 (each gives one ratio per robot)
#   --ticks N            timed TSID ticks per loop and round, default 2000
#   --block B            TSID ticks per block, default 20 (~4 ms); ours, TSID torso+bounds and TSID
#                        base take turns, our blocks as long in time (k·B ticks, k ≈ 5)
#   --callgrind-ticks T  ticks counted under callgrind, default 2000 (per robot)
#
# Builds TSID's tick library with scripts/bench_tsid.sh --build-only (idempotent), and the
# examples tick_vs_tsid (the timing, which loads libtsid_tick.so with dlopen) and tick_profile
# (the callgrind run). Prints per round the three medians and the ratios, then per robot the
# median and spread of the ratio over the rounds and the split of our tick (dynamics /
# assembly+condensing / solve), then instructions per tick (Controller::step inclusive, from
# callgrind's --toggle-collect; profiles in out/bench/callgrind.<robot>.out).
#
# Environment: BENCH_CPU=N pins the timing to one CPU with taskset.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

ROUNDS=7
TICKS=2000
BLOCK=20
CG_TICKS=2000
CALLGRIND=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --rounds) ROUNDS="$2"; shift 2 ;;
    --ticks) TICKS="$2"; shift 2 ;;
    --block) BLOCK="$2"; shift 2 ;;
    --callgrind-ticks) CG_TICKS="$2"; shift 2 ;;
    --no-callgrind) CALLGRIND=0; shift ;;
    -h | --help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done

bash scripts/setup.sh >&2
bash scripts/bench_tsid.sh --build-only
cargo build --release --quiet --example tick_vs_tsid --example tick_profile
BIN="${CARGO_TARGET_DIR:-target}/release/examples"
mkdir -p out/bench

export OMP_NUM_THREADS=1
RUN=()
if [[ -n "${BENCH_CPU:-}" ]]; then RUN=(taskset -c "$BENCH_CPU"); fi
echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git rev-parse --short HEAD 2>/dev/null || echo '?'), $(getconf _NPROCESSORS_ONLN) CPUs"
"${RUN[@]}" "$BIN/tick_vs_tsid" --lib .deps/tsid-build/libtsid_tick.so --cfg .deps/tsid-build/cfg \
  --rounds "$ROUNDS" --ticks "$TICKS" --block "$BLOCK"

if [[ "$CALLGRIND" == 1 ]]; then
  if ! command -v valgrind > /dev/null; then
    echo "callgrind: valgrind not installed (apt-get install valgrind), skipped"
    exit 0
  fi
  for robot in talos g1; do
    out="out/bench/callgrind.$robot.out"
    WBC_ROBOT=$robot WBC_TICKS=$CG_TICKS valgrind --tool=callgrind --callgrind-out-file="$out" \
      --toggle-collect='*Controller::step*' "$BIN/tick_profile" > /dev/null 2>&1
    # tick_profile calls step once before its CG_TICKS timed ticks.
    total=$(callgrind_annotate "$out" 2> /dev/null | awk '/PROGRAM TOTALS/ && !done { gsub(",", "", $1); print $1; done = 1 }')
    echo "callgrind $robot: $(( total / (CG_TICKS + 1) )) instructions per tick (Controller::step inclusive, $((CG_TICKS + 1)) ticks, $total in all)"
  done
fi
