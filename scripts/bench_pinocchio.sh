#!/usr/bin/env bash
# Side-by-side benchmark of Pinocchio 4.0.0 (C++) on TALOS reduced and Unitree G1.
#
#   scripts/bench_pinocchio.sh [bench args...]     e.g. --batches 500 --calls 1000
#
# Idempotent: creates .deps/peers-venv and installs the pinned cmeel wheels
# (bench/pinocchio/requirements.txt) if needed, fetches the robots into .deps/py
# if missing, (re)builds bench/pinocchio/bench.cpp when the source or the flags
# changed, then runs it for both robots and writes out/bench/pinocchio.json.
#
# Environment:
#   PINOCCHIO_BENCH_MODE=header (default) | lib
#       header: the algorithms are instantiated from Pinocchio's headers in
#               bench.cpp and compiled with -O3 -march=native (the wheel's
#               libraries are only used to parse the URDF);
#       lib:    PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION, so rnea/crba/... run
#               the wheel's precompiled code (generic x86-64, SSE2) instead.
#   BENCH_CPU=N     pin the run to one CPU with taskset (optional).
#   BENCH_JSON=PATH where to write the JSON (default out/bench/pinocchio.json).
#   PYTHON=python3  interpreter used to create the venv.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

MODE="${PINOCCHIO_BENCH_MODE:-header}"
case "$MODE" in
  header | lib) ;;
  *) echo "PINOCCHIO_BENCH_MODE must be 'header' or 'lib' (got '$MODE')" >&2; exit 2 ;;
esac

VENV="$ROOT/.deps/peers-venv"
REQS="$ROOT/bench/pinocchio/requirements.txt"
SRC="$ROOT/bench/pinocchio/bench.cpp"
BUILD="$ROOT/.deps/peers-build/pinocchio"
JSON="${BENCH_JSON:-$ROOT/out/bench/pinocchio.json}"
ROBOTS="$ROOT/.deps/py/cmeel.prefix/share/example-robot-data/robots"

log() { echo "[bench_pinocchio] $*" >&2; }

# --- 1. venv with the pinned wheels -----------------------------------------
if [[ ! -x "$VENV/bin/python" ]]; then
  log "creating $VENV"
  "${PYTHON:-python3}" -m venv "$VENV"
fi
REQS_STAMP="$VENV/.bench_pinocchio_reqs"
if [[ ! -f "$REQS_STAMP" ]] || ! cmp -s "$REQS" "$REQS_STAMP"; then
  log "installing pinned wheels from $REQS"
  "$VENV/bin/pip" install --disable-pip-version-check -q -r "$REQS"
  cp "$REQS" "$REQS_STAMP"
fi

# --- 2. robots ----------------------------------------------------------------
TALOS_URDF="$ROBOTS/talos_data/robots/talos_reduced.urdf"
G1_URDF="$ROBOTS/g1_description/urdf/g1_29dof_rev_1_0.urdf"
if [[ ! -f "$TALOS_URDF" || ! -f "$G1_URDF" ]]; then
  log "fetching example-robot-data 6.0.0 into .deps/py"
  "$VENV/bin/pip" install --disable-pip-version-check -q --target "$ROOT/.deps/py" \
    example-robot-data==6.0.0 --no-deps
fi

# --- 3. locate headers and libraries inside the venv's cmeel prefix ----------
PREFIX="$(find "$VENV/lib" -maxdepth 4 -type d -name cmeel.prefix | head -n1)"
[[ -n "$PREFIX" && -f "$PREFIX/include/pinocchio/config.hpp" ]] ||
  { echo "no cmeel.prefix with Pinocchio headers under $VENV" >&2; exit 1; }
dir_of() { # dir_of <relative file> <search root>: folder that holds it
  local hit
  hit="$(find "$2" -path "*/$1" -print -quit 2>/dev/null)"
  [[ -n "$hit" ]] || { echo "not found under $2: $1" >&2; exit 1; }
  echo "${hit%/"$1"}"
}
EIGEN_INC="$(dir_of Eigen/Core "$PREFIX/include")"
URDF_INC="$(dir_of urdf_model/model.h "$PREFIX/include")"
BOOST_INC="$(dir_of boost/version.hpp "$PREFIX/include")"
PIN_LIB="$(dir_of libpinocchio_default.so "$PREFIX")"
LIBDIRS=("$PIN_LIB")
for d in "$PREFIX/lib" "$PREFIX/lib64"; do
  [[ -d "$d" && "$d" != "$PIN_LIB" ]] && LIBDIRS+=("$d")
done

# --- 4. build -----------------------------------------------------------------
CXX="${CXX:-g++}"
CXXFLAGS=(-std=c++17 -O3 -march=native -DNDEBUG -w)
# Definitions the wheel's CMake targets export (pinocchioTargets.cmake).
CXXFLAGS+=(-DPINOCCHIO_WITH_URDFDOM
  -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12)
# ABI: the wheel is built for generic x86-64 (SSE2), i.e. 16-byte Eigen
# alignment and plain malloc/free for Eigen's heap. With -march=native (AVX)
# Eigen would pick 32/64-byte alignment and its own aligned malloc, and objects
# crossing into the wheel's libraries (Model/Data) crash on free().
CXXFLAGS+=(-DEIGEN_MAX_ALIGN_BYTES=16 -DEIGEN_MALLOC_ALREADY_ALIGNED=1)
if [[ "$MODE" == lib ]]; then
  CXXFLAGS+=(-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION)
fi
CXXFLAGS+=("-DBENCH_MODE=\"$MODE\"")
CXXFLAGS+=(-I"$PREFIX/include" -I"$EIGEN_INC" -I"$URDF_INC" -I"$BOOST_INC")
LDFLAGS=()
for d in "${LIBDIRS[@]}"; do LDFLAGS+=(-L"$d" -Wl,-rpath,"$d"); done
LDLIBS=(-lpinocchio_parsers -lpinocchio_default -lurdfdom_model
  -lboost_serialization -lboost_filesystem)

mkdir -p "$BUILD" "$(dirname "$JSON")"
BIN="$BUILD/bench_$MODE"
BUILD_STAMP="$BIN.cmd"
CMD_STR="$CXX ${CXXFLAGS[*]} $SRC -o $BIN ${LDFLAGS[*]} ${LDLIBS[*]} | $("$CXX" --version | head -n1)"
if [[ ! -x "$BIN" || "$SRC" -nt "$BIN" || ! -f "$BUILD_STAMP" ]] ||
   [[ "$(cat "$BUILD_STAMP")" != "$CMD_STR" ]]; then
  log "compiling $SRC ($MODE mode; takes 1-3 min)"
  "$CXX" "${CXXFLAGS[@]}" "$SRC" -o "$BIN.tmp" "${LDFLAGS[@]}" "${LDLIBS[@]}"
  mv "$BIN.tmp" "$BIN"
  echo "$CMD_STR" > "$BUILD_STAMP"
fi

# --- 5. run -------------------------------------------------------------------
export OMP_NUM_THREADS=1
RUN=()
if [[ -n "${BENCH_CPU:-}" ]]; then RUN=(taskset -c "$BENCH_CPU"); fi
LOAD1="$(cut -d' ' -f1 /proc/loadavg)"
log "running ($MODE mode, OMP_NUM_THREADS=1${BENCH_CPU:+, cpu $BENCH_CPU}); load: $(cut -d' ' -f1-3 /proc/loadavg)"
if awk -v l="$LOAD1" 'BEGIN { exit !(l > 1.5) }'; then
  log "warning: load average $LOAD1 on $(getconf _NPROCESSORS_ONLN) cores: wall-clock figures will be inflated" \
    "(the thread-CPU-time medians on stderr and in the JSON are less affected)"
fi
"${RUN[@]}" "$BIN" "$@" --json "$JSON" \
  --robot talos "$TALOS_URDF" \
    left_sole_link right_sole_link gripper_left_base_link gripper_right_base_link \
  --robot g1 "$G1_URDF" \
    left_ankle_roll_link right_ankle_roll_link left_rubber_hand right_rubber_hand
log "wrote $JSON"
