#!/usr/bin/env bash
# TSID 1.10.0 beside the scaling benchmark (docs/benchmarks.md, "How the cost grows"): the
# configurations of examples/scaling/ that TSID can pose (one weighted level, no self-contact;
# talos_contacts_8 without its two thigh-on-calf self-contacts as talos_contacts_8_env), written
# by `examples/scaling.rs --tsid-cfg` and timed in interleaved blocks by bench/tsid/scaling.cpp.
#
#   scripts/bench_tsid_scaling.sh [--out DIR] [--rounds R] [--block B]
#
#   --out DIR    where tsid.csv goes (default out/scaling)
#   --rounds R   interleaved rounds (default 40), --block B ticks per round (default 250)
#
# Uses the TSID environment that scripts/bench_tsid.sh provisions (.deps/tsid-venv, pinned
# wheels; run that script once first), builds into .deps/tsid-scaling-build. OMP_NUM_THREADS=1.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

OUT=out/scaling
ROUNDS=40
BLOCK=250
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT="$2"; shift 2 ;;
    --rounds) ROUNDS="$2"; shift 2 ;;
    --block) BLOCK="$2"; shift 2 ;;
    -h | --help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done

log() { echo "[bench_tsid_scaling] $*" >&2; }

VENV="$ROOT/.deps/tsid-venv"
PREFIX="$(find "$VENV/lib" -maxdepth 4 -type d -name cmeel.prefix 2> /dev/null | head -n1)"
[[ -n "$PREFIX" && -f "$PREFIX/include/tsid/config.hh" && -f "$PREFIX/lib/libtsid.so" ]] ||
  { echo "no TSID environment under $VENV: run scripts/bench_tsid.sh once" >&2; exit 1; }

SRC="$ROOT/bench/tsid/scaling.cpp"
BUILD="$ROOT/.deps/tsid-scaling-build"
BIN="$BUILD/tsid_scaling"
CXX="${CXX:-g++}"
# The flags of scripts/bench_tsid.sh (the wheels' Eigen ABI and Pinocchio definitions), as an
# executable.
CXXFLAGS=(-std=c++17 -O3 -DNDEBUG -w
  -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
  -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
  -I"$PREFIX/include" -I"$PREFIX/include/pinocchio/deprecated" -I"$PREFIX/include/eigen3")
LDFLAGS=(-L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib")
LDLIBS=(-ltsid -leiquadprog -lpinocchio_default -lpinocchio_parsers)
mkdir -p "$BUILD" "$OUT"
CMD_STR="$CXX ${CXXFLAGS[*]} $SRC -o $BIN ${LDFLAGS[*]} ${LDLIBS[*]} | $("$CXX" --version | head -n1)"
if [[ ! -x "$BIN" || "$SRC" -nt "$BIN" || ! -f "$BIN.cmd" || "$(cat "$BIN.cmd")" != "$CMD_STR" ]]; then
  log "compiling $SRC"
  nice -n 5 "$CXX" "${CXXFLAGS[@]}" "$SRC" -o "$BIN.tmp" "${LDFLAGS[@]}" "${LDLIBS[@]}"
  mv "$BIN.tmp" "$BIN"
  echo "$CMD_STR" > "$BIN.cmd"
fi

CARGO_INCREMENTAL=0 nice -n 5 cargo build --release --example scaling
CFG="$BUILD/cfg"
rm -rf "$CFG"
"$ROOT/target/release/examples/scaling" --tsid-cfg "$CFG"
export OMP_NUM_THREADS=1
log "$(date -u '+%F %T') UTC, load $(cut -d' ' -f1-3 /proc/loadavg); $ROUNDS rounds of $BLOCK ticks"
"$BIN" "$ROUNDS" "$BLOCK" "$CFG"/*.cfg | tee "$OUT/tsid.csv"
