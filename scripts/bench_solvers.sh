#!/usr/bin/env bash
# QP solver comparison on the QPs the controller really solves (bench/solvers/README.md): our
# dense backend, ProxQP dense 0.8.0 and eiquadprog-fast 1.3.2 (TSID's solver), same QPs, same
# process, interleaved in blocks of ticks.
#
#   scripts/bench_solvers.sh [--rounds R] [--block B] [--ticks N] [--eps-abs E[,E...]]
#
#   --rounds R    rounds over every QP file, default 5 (each solver starts fresh every round)
#   --block B     ticks per interleaved block, default 20
#   --ticks N     ticks exported per scene, default 400 (two QPs per tick: two priority levels)
#   --eps-abs E   ProxQP's absolute tolerance(s), one ProxQP row each, default 1e-5,1e-7
#
# Idempotent: creates .deps/solvers-venv with the pinned wheels (bench/solvers/requirements.txt),
# compiles bench/solvers/solvers.cpp into .deps/solvers-build/libpeer_{eiquadprog,proxqp}.so
# when the source or the command changed, builds wbc-sim and the driver (example
# `solver_bench`), exports the QPs of two closed-loop MuJoCo runs into out/qp/ (wbc-sim
# export-qp: TALOS walking, 1.7 s on, i.e. the end of the first single support, the landing,
# double support and the next lift-off; TALOS crouched with the right hand pressed on a table,
# 5.8 s on), then prints the table and writes out/bench/solvers.json.
#
# Environment: BENCH_CPU=N pins the run to one CPU with taskset; PYTHON (python3) creates the
# venv.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

ROUNDS=5
BLOCK=20
TICKS=400
EPS="1e-5,1e-7"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --rounds) ROUNDS="$2"; shift 2 ;;
    --block) BLOCK="$2"; shift 2 ;;
    --ticks) TICKS="$2"; shift 2 ;;
    --eps-abs) EPS="$2"; shift 2 ;;
    -h | --help) sed -n '2,23p' "$0"; exit 0 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done

log() { echo "[bench_solvers] $*" >&2; }

bash scripts/setup.sh >&2

VENV="$ROOT/.deps/solvers-venv"
REQS="$ROOT/bench/solvers/requirements.txt"
SRC="$ROOT/bench/solvers/solvers.cpp"
BUILD="$ROOT/.deps/solvers-build"
QPS="$ROOT/out/qp"
OUT="$ROOT/out/bench"

# --- 1. venv with the pinned wheels -----------------------------------------
if [[ ! -x "$VENV/bin/python" ]]; then
  log "creating $VENV"
  "${PYTHON:-python3}" -m venv "$VENV"
fi
STAMP="$VENV/.bench_solvers_reqs"
if [[ ! -f "$STAMP" ]] || ! cmp -s "$REQS" "$STAMP"; then
  log "installing pinned wheels from $REQS"
  "$VENV/bin/pip" install --disable-pip-version-check -q --only-binary=:all: -r "$REQS"
  cp "$REQS" "$STAMP"
fi
PREFIX="$(find "$VENV/lib" -maxdepth 4 -type d -name cmeel.prefix | head -n1)"
[[ -n "$PREFIX" && -f "$PREFIX/include/proxsuite/proxqp/dense/dense.hpp" &&
   -f "$PREFIX/include/eiquadprog/eiquadprog-fast.hpp" && -f "$PREFIX/lib/libeiquadprog.so" ]] ||
  { echo "no cmeel.prefix with the ProxQP and eiquadprog headers under $VENV" >&2; exit 1; }

# --- 2. the two peer libraries ----------------------------------------------
CXX="${CXX:-g++}"
mkdir -p "$BUILD" "$QPS" "$OUT"
COMMON=(-std=c++17 -O3 -DNDEBUG -w -fPIC -shared -I"$PREFIX/include" -I"$PREFIX/include/eigen3")
build() { # name, "compile flags", "link flags"
  local name="$1" lib="$BUILD/libpeer_$1.so"
  local -a flags link
  read -r -a flags <<< "$2"
  read -r -a link <<< "$3"
  local cmd="$CXX ${COMMON[*]} ${flags[*]} $SRC -o $lib ${link[*]} | $("$CXX" --version | head -n1)"
  if [[ ! -f "$lib" || "$SRC" -nt "$lib" || ! -f "$lib.cmd" ]] || [[ "$(cat "$lib.cmd")" != "$cmd" ]]; then
    log "compiling $name (about 40 s)"
    "$CXX" "${COMMON[@]}" "${flags[@]}" "$SRC" -o "$lib.tmp" "${link[@]}"
    mv "$lib.tmp" "$lib"
    echo "$cmd" > "$lib.cmd"
  fi
}
# eiquadprog: the solver is the wheel's generic x86-64 library; keep its Eigen ABI.
build eiquadprog -DPEER_EIQUADPROG "-L$PREFIX/lib -Wl,-rpath,$PREFIX/lib -leiquadprog"
# ProxQP: header-only, compiled for this CPU; its template code kept private to the library.
build proxqp "-DPEER_PROXQP -march=native -fvisibility=hidden" ""

# --- 3. our binaries and the exported QPs -------------------------------------
cargo build --release --quiet -p wbc-sim --bin wbc-sim
cargo build --release --quiet --example solver_bench
BIN="${CARGO_TARGET_DIR:-target}/release"
"$BIN/wbc-sim" export-qp scenarios/talos_walk.toml --from 1.7 --ticks "$TICKS" \
  --out "$QPS/talos_walk.json" >&2
"$BIN/wbc-sim" export-qp scenarios/talos_table_hold.toml --from 5.8 --ticks "$TICKS" \
  --out "$QPS/talos_table_hold.json" >&2

# --- 4. run -------------------------------------------------------------------
export OMP_NUM_THREADS=1
RUN=()
if [[ -n "${BENCH_CPU:-}" ]]; then RUN=(taskset -c "$BENCH_CPU"); fi
log "$(getconf _NPROCESSORS_ONLN) CPUs, load: $(cut -d' ' -f1-3 /proc/loadavg)"
"${RUN[@]}" "$BIN/examples/solver_bench" --eiquadprog "$BUILD/libpeer_eiquadprog.so" \
  --proxqp "$BUILD/libpeer_proxqp.so" --rounds "$ROUNDS" --block "$BLOCK" --eps-abs "$EPS" \
  --json "$OUT/solvers.json" "$QPS/talos_walk.json" "$QPS/talos_table_hold.json"
