#!/usr/bin/env bash
# How the control tick's cost grows with contacts, strict priority levels and joints (issue #18
# item 3): the configurations of examples/scaling/ (tests/common/scaling.rs), timed in one
# process in interleaved blocks by examples/scaling.rs (medians and p99, split into dynamics /
# assembly and condensing / solve), then each one's instructions per tick counted with callgrind
# (Controller::step inclusive, dynamics::compute_all, DenseBackend::solve), then the least-squares
# growth printed and the figures drawn.
#
#   scripts/bench_scaling.sh [--out DIR] [--rounds R] [--block B] [--ticks N] [--no-callgrind]
#
#   --out DIR       where ticks.csv, instructions.csv and <axis>.svg go (default out/scaling;
#                   docs/scaling holds the recorded run of docs/benchmarks.md)
#   --rounds R      interleaved rounds (default 40), --block B ticks per configuration and round
#                   (default 250)
#   --ticks N       ticks counted by callgrind per configuration (default 500, after 20 uncounted)
#   --no-callgrind  timings only
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

OUT=out/scaling
ROUNDS=40
BLOCK=250
TICKS=500
CALLGRIND=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT="$2"; shift 2 ;;
    --rounds) ROUNDS="$2"; shift 2 ;;
    --block) BLOCK="$2"; shift 2 ;;
    --ticks) TICKS="$2"; shift 2 ;;
    --no-callgrind) CALLGRIND=0; shift ;;
    -h | --help) sed -n '2,19p' "$0"; exit 0 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done

log() { echo "[bench_scaling] $*" >&2; }

CARGO_INCREMENTAL=0 nice -n 5 cargo build --release --example scaling
BIN="$ROOT/target/release/examples/scaling"
mkdir -p "$OUT"
log "$(date -u '+%F %T') UTC, $(git rev-parse --short HEAD), load $(cut -d' ' -f1-3 /proc/loadavg)"
"$BIN" --out "$OUT" --rounds "$ROUNDS" --block "$BLOCK"

if [[ "$CALLGRIND" == 1 ]]; then
  command -v valgrind > /dev/null || { echo "valgrind not found (--no-callgrind skips it)" >&2; exit 1; }
  # Inclusive instructions of the function whose name ends with $2 in the annotation $1: the
  # largest of its lines (the others are the parts inlined from other files).
  inclusive() { grep -E ":[^ ]*$2( |\$)" "$1" | awk '{v = $1; gsub(",", "", v); v += 0; if (v > m) m = v} END {printf "%d\n", m}'; }
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' EXIT
  csv="$OUT/instructions.csv"
  echo "axis,file,x,ticks,instructions,dynamics,assembly,solve" > "$csv.tmp"
  while IFS=, read -r axis file x; do
    log "callgrind: $file ($TICKS ticks)"
    WBC_SCALING_ONLY="$file" WBC_TICKS="$TICKS" valgrind --tool=callgrind -q \
      --callgrind-out-file="$tmp/$file.out" --toggle-collect='*measured_ticks*' "$BIN"
    callgrind_annotate --inclusive=yes --threshold=100 "$tmp/$file.out" > "$tmp/$file.txt" 2> /dev/null
    step=$(inclusive "$tmp/$file.txt" 'wbc_runtime::controller::Controller::step')
    dynm=$(inclusive "$tmp/$file.txt" 'wbc_runtime::dynamics::compute_all')
    solve=$(inclusive "$tmp/$file.txt" 'wbc_runtime::qp::dense::DenseBackend as wbc_runtime::qp::backend::QpBackend>::solve')
    echo "$axis,$file,$x,$TICKS,$((step / TICKS)),$((dynm / TICKS)),$(((step - dynm - solve) / TICKS)),$((solve / TICKS))" >> "$csv.tmp"
  done < <("$BIN" --list)
  mv "$csv.tmp" "$csv"
  cat "$csv"
fi
"$BIN" --plot "$OUT"
