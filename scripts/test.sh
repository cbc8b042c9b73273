#!/usr/bin/env bash
# The README's test command: provisions what is missing (scripts/setup.sh), then runs every test
# of the workspace in the optimised test profile.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
# A fresh build gains nothing from incremental-compilation caches, and they cost gigabytes of disk.
export CARGO_INCREMENTAL=${CARGO_INCREMENTAL:-0}
cargo test --workspace --all-targets "$@"
# Once more on the portable linear-algebra kernels (what ARM robot computers run; on x86-64 the
# AVX2 ones ran above), reusing the binaries built above (both packages selected, so the features
# resolve as for the workspace): the runtime's unit tests (among them
# `kernel_path_reports_the_dispatch`, which prints the path and fails unless it is the portable
# one) and QP tests, then the controller tests.
echo "== again with WBC_KERNELS=portable: runtime unit and QP tests, controller tests"
WBC_KERNELS=portable cargo test -p wbc-runtime -p wbc --lib \
    --test qp_backends --test qp_alloc \
    --test controller_talos --test controller_zero_alloc --test controller_nullspace \
    --test controller_nullspace_alloc --test controller_thermal --test controller_thermal_alloc \
    --test controller_soak "$@"
# The Python bindings: a venv under .deps/, `pip install ./python`, pytest, the MuJoCo example
# (the C ABI's C++ example ran above, as `cargo test -p wbc-capi --test cpp_example`).
bash scripts/test_python.sh
