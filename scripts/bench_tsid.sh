#!/usr/bin/env bash
# Side-by-side benchmark of TSID 1.10.0 (C++ and Python) on TALOS reduced and Unitree G1:
# the whole-body inverse-dynamics tick computeProblemData + SolverHQuadProgFast::solve +
# getActuatorForces, standing on two Contact6d feet (see bench/tsid/README.md).
#
#   scripts/bench_tsid.sh [--ticks N] [--warmup W] [--block B] [--fixed] [--build-only]
#
#   --ticks N   timed ticks per (robot, variant, language), default 5000 (after --warmup W, 500)
#   --block B   ticks per interleaved block, default 100
#   --fixed     keep the standing state fixed instead of integrating the solution (dt = 1 ms)
#   --build-only  stop after building libtsid_tick.so and writing the robot setups (.deps/tsid-build/
#               cfg), for harnesses that load the library themselves (scripts/bench_tick.sh)
#
# Idempotent: creates .deps/tsid-venv with the pinned wheels (bench/tsid/requirements.txt plus
# the libtsid cp314 wheel re-tagged py3-none), fetches the robots into .deps/py if missing,
# (re)builds bench/tsid/bench.cpp into .deps/tsid-build/libtsid_tick.so when the source or the
# flags changed, then runs bench/tsid/bench_tsid.py, which times the C++ tick (through ctypes)
# and the Python tick in one process and writes out/bench/tsid.json. Never runs cargo.
#
# Environment:
#   BENCH_CPU=N     pin the run to one CPU with taskset (optional).
#   PYTHON=python3  interpreter used to create the venv (3.11 here).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

TICKS=5000
WARMUP=500
BLOCK=100
FIXED=()
BUILD_ONLY=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --ticks) TICKS="$2"; shift 2 ;;
    --warmup) WARMUP="$2"; shift 2 ;;
    --block) BLOCK="$2"; shift 2 ;;
    --fixed) FIXED=(--fixed); shift ;;
    --build-only) BUILD_ONLY=1; shift ;;
    -h | --help) sed -n '2,23p' "$0"; exit 0 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done

VENV="$ROOT/.deps/tsid-venv"
WHEELS="$ROOT/.deps/tsid-wheels"
REQS="$ROOT/bench/tsid/requirements.txt"
SRC="$ROOT/bench/tsid/bench.cpp"
PY="$ROOT/bench/tsid/bench_tsid.py"
BUILD="$ROOT/.deps/tsid-build"
OUT="$ROOT/out/bench"
ROBOTS="$ROOT/.deps/py/cmeel.prefix/share/example-robot-data/robots"

LIBTSID_CP314="libtsid-1.10.0-0-cp314-cp314-manylinux_2_28_x86_64.whl"
LIBTSID_PY3="libtsid-1.10.0-0-py3-none-manylinux_2_28_x86_64.whl"
LIBTSID_SHA256="4ca43338d79c120feba69ed168511ddeff08a1e9ea623fd18eadc6ca76df4ff8"

log() { echo "[bench_tsid] $*" >&2; }

# --- 1. venv with the pinned wheels -----------------------------------------
if [[ ! -x "$VENV/bin/python" ]]; then
  log "creating $VENV"
  "${PYTHON:-python3}" -m venv "$VENV"
fi
mkdir -p "$WHEELS"
if [[ ! -f "$WHEELS/$LIBTSID_PY3" ]]; then
  if [[ ! -f "$WHEELS/$LIBTSID_CP314" ]]; then
    log "downloading the cp314 libtsid==1.10.0 wheel"
    "$VENV/bin/pip" download --disable-pip-version-check -q --no-deps --only-binary=:all: \
      --python-version 3.14 --implementation cp --abi cp314 \
      --platform manylinux_2_28_x86_64 -d "$WHEELS" libtsid==1.10.0
  fi
  sum="$(sha256sum "$WHEELS/$LIBTSID_CP314" | cut -d' ' -f1)"
  [[ "$sum" == "$LIBTSID_SHA256" ]] ||
    { echo "unexpected sha256 of $LIBTSID_CP314: $sum" >&2; exit 1; }
  # Only a C++ library inside (no Python module): valid for any interpreter.
  cp "$WHEELS/$LIBTSID_CP314" "$WHEELS/$LIBTSID_PY3"
fi
REQS_STAMP="$VENV/.bench_tsid_reqs"
if [[ ! -f "$REQS_STAMP" ]] || ! cmp -s "$REQS" "$REQS_STAMP"; then
  log "installing pinned wheels from $REQS + $LIBTSID_PY3"
  "$VENV/bin/pip" install --disable-pip-version-check -q "$WHEELS/$LIBTSID_PY3" -r "$REQS"
  cp "$REQS" "$REQS_STAMP"
fi

# --- 2. robots ----------------------------------------------------------------
if [[ ! -f "$ROBOTS/talos_data/robots/talos_reduced.urdf" ||
      ! -f "$ROBOTS/g1_description/urdf/g1_29dof_rev_1_0.urdf" ]]; then
  log "fetching example-robot-data 6.0.0 into .deps/py"
  "$VENV/bin/pip" install --disable-pip-version-check -q --target "$ROOT/.deps/py" \
    example-robot-data==6.0.0 --no-deps
fi

# --- 3. build -----------------------------------------------------------------
PREFIX="$(find "$VENV/lib" -maxdepth 4 -type d -name cmeel.prefix | head -n1)"
[[ -n "$PREFIX" && -f "$PREFIX/include/tsid/config.hh" && -f "$PREFIX/lib/libtsid.so" ]] ||
  { echo "no cmeel.prefix with TSID headers and libtsid.so under $VENV" >&2; exit 1; }
CXX="${CXX:-g++}"
# No -march=native: the hot code is libtsid's (built for generic x86-64), and the objects that
# cross into it (tasks with fixed-size Eigen members, SE3, ...) must keep the wheel's Eigen ABI
# (16-byte alignment). bench.cpp itself only glues the calls together.
CXXFLAGS=(-std=c++17 -O3 -DNDEBUG -w -fPIC -shared)
# Definitions the wheels' CMake targets export (pinocchioTargets.cmake).
CXXFLAGS+=(-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
  -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12)
CXXFLAGS+=(-I"$PREFIX/include" -I"$PREFIX/include/pinocchio/deprecated" -I"$PREFIX/include/eigen3")
LDFLAGS=(-L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib")
LDLIBS=(-ltsid -leiquadprog -lpinocchio_default)

mkdir -p "$BUILD" "$OUT"
BIN="$BUILD/libtsid_tick.so"
BUILD_STAMP="$BIN.cmd"
CMD_STR="$CXX ${CXXFLAGS[*]} $SRC -o $BIN ${LDFLAGS[*]} ${LDLIBS[*]} | $("$CXX" --version | head -n1)"
if [[ ! -f "$BIN" || "$SRC" -nt "$BIN" || ! -f "$BUILD_STAMP" ]] ||
   [[ "$(cat "$BUILD_STAMP")" != "$CMD_STR" ]]; then
  log "compiling $SRC (about 40 s)"
  "$CXX" "${CXXFLAGS[@]}" "$SRC" -o "$BIN.tmp" "${LDFLAGS[@]}" "${LDLIBS[@]}"
  mv "$BIN.tmp" "$BIN"
  echo "$CMD_STR" > "$BUILD_STAMP"
fi

# --- 4. run -------------------------------------------------------------------
export OMP_NUM_THREADS=1
export PYTHONWARNINGS=ignore
RUN=()
if [[ -n "${BENCH_CPU:-}" ]]; then RUN=(taskset -c "$BENCH_CPU"); fi
"$VENV/bin/python" "$PY" setup "$BUILD/cfg" --robots "$ROBOTS"
if [[ "$BUILD_ONLY" == 1 ]]; then
  log "built $BIN and $BUILD/cfg"
  exit 0
fi
log "running $TICKS ticks (+$WARMUP warm-up) per robot, variant and language, blocks of $BLOCK" \
  "(${FIXED:+fixed state, }OMP_NUM_THREADS=1${BENCH_CPU:+, cpu $BENCH_CPU});" \
  "load: $(cut -d' ' -f1-3 /proc/loadavg)"
"${RUN[@]}" "$VENV/bin/python" "$PY" run --robots "$ROBOTS" --lib "$BIN" --cfg "$BUILD/cfg" \
  --ticks "$TICKS" --warmup "$WARMUP" --block "$BLOCK" "${FIXED[@]}" --json "$OUT/tsid.json"
