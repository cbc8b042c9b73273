#!/usr/bin/env bash
# The README's demo command: provisions what is missing, builds in release, compiles the TALOS
# balance spec (printing its QP layout), then runs it closed loop in MuJoCo — 10 s standing with
# the CoM swaying ±4 cm at 0.5 Hz — printing the metrics table and writing CSV and plots to
# out/demo/talos_stand_sway/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
cargo build --release --quiet -p wbc --bin wbc-compile -p wbc-sim --bin wbc-sim
./target/release/wbc-compile --explain examples/talos_balance.toml
echo
./target/release/wbc-sim run scenarios/talos_stand_sway.toml --out out/demo
echo
echo "plots and samples: out/demo/talos_stand_sway/"
