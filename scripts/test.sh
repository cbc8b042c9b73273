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
# AVX2 ones ran above): the runtime's and the root crate's unit tests (among them `kernel_path_reports_the_dispatch`,
# which prints the path and fails unless it is the portable one) and QP tests, then the
# controller tests. The binaries built above are run again as they are: a narrower
# `cargo test -p ...` would resolve the dependencies' features differently and rebuild them.
echo "== again with WBC_KERNELS=portable: runtime unit and QP tests, controller tests"
portable=(wbc_runtime wbc qp_backends qp_alloc controller_talos controller_zero_alloc
    controller_nullspace controller_nullspace_alloc controller_thermal controller_thermal_alloc
    controller_soak)
cargo test --workspace --all-targets --no-run --message-format=json "$@" 2>/dev/null |
    python3 -c '
import json, sys
want = set(sys.argv[1:])
for line in sys.stdin:
    m = json.loads(line)
    t = m.get("target", {})
    if m.get("reason") == "compiler-artifact" and m.get("executable") and t.get("name") in want:
        print(m["manifest_path"].rsplit("/", 1)[0] + "\t" + m["executable"])
' "${portable[@]}" > "${TMPDIR:-/tmp}/wbc-portable-tests"
mapfile -t runs < "${TMPDIR:-/tmp}/wbc-portable-tests"
[[ ${#runs[@]} -eq ${#portable[@]} ]] || {
    echo "expected ${#portable[@]} test binaries, found: ${runs[*]}" >&2; exit 1; }
for run in "${runs[@]}"; do
    dir=${run%%$'\t'*} bin=${run#*$'\t'}
    echo "-- ${bin##*/}"
    # In the package's folder, as cargo runs it.
    (cd "$dir" && WBC_KERNELS=portable "$bin" -q)
done
# wbc-sim's optional live viewer (winit, egui: not in the default build) still compiles.
echo "== cargo check -p wbc-sim --features viewer"
cargo check -p wbc-sim --features viewer
# The Python bindings: a venv under .deps/, `pip install ./python`, pytest, the MuJoCo example
# (the C ABI's C++ example ran above, as `cargo test -p wbc-capi --test cpp_example`).
bash scripts/test_python.sh
