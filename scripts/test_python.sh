#!/usr/bin/env bash
# The Python bindings' part of the README's test command (called by scripts/test.sh): a virtual
# environment under .deps/ with maturin, NumPy, pytest and MuJoCo's official bindings (installed
# when missing), `pip install ./python` into it, the pytest suite, then the MuJoCo example
# (python/examples/mujoco_stand.py, 4 s of standing sway).
#
# Environment:
#   WBC_VENV=DIR          the virtual environment (default .deps/venv)
#   WBC_WHEEL_PROFILE=P   cargo profile of the wheel built here (default dev: it reuses the
#                         optimised dependencies `cargo test` built (not `test`: that profile
#                         builds a test harness, which Python cannot load); `pip install ./python`
#                         outside this script builds release)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

VENV=${WBC_VENV:-.deps/venv}
python=${PYTHON:-python3}
command -v "$python" >/dev/null || python=python
if [[ ! -x $VENV/bin/python ]]; then
    "$python" -m venv "$VENV"
fi
pip=("$VENV/bin/python" -m pip --disable-pip-version-check -q)
# Pinned: what the suite was written against (mujoco: the version of .deps/py's libmujoco).
reqs=(maturin==1.16.0 numpy==2.4.6 pytest==9.2.0 mujoco==3.17.0)
if ! "$VENV/bin/python" -c 'import maturin, numpy, pytest, mujoco' 2>/dev/null; then
    "${pip[@]}" install "${reqs[@]}"
fi
echo "== pip install ./python (wbc wheel, cargo profile ${WBC_WHEEL_PROFILE:-dev})"
MATURIN_PEP517_ARGS="--profile ${WBC_WHEEL_PROFILE:-dev}" \
    PATH="$PWD/$VENV/bin:$PATH" "${pip[@]}" install --no-build-isolation ./python
echo "== pytest python/tests"
# Exit code 5 (no test collected) is a failure like any other non-zero code.
"$VENV/bin/python" -m pytest -q python/tests
echo "== python/examples/mujoco_stand.py"
"$VENV/bin/python" python/examples/mujoco_stand.py 4
