"""Table of times, ours (criterion) vs Pinocchio C++ (out/bench/pinocchio.json), as medians and
as minima over batches (the minimum is the figure least disturbed by a busy machine)."""
import json
import os
import pathlib

root = pathlib.Path(__file__).resolve().parent.parent
# criterion writes under the cargo target directory, which CARGO_TARGET_DIR may move.
target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", root / "target"))
pin = json.loads((root / "out/bench/pinocchio.json").read_text())["robots"]
algos = ["rnea", "crba", "jacobians4", "com_jacobian", "all_terms"]
print(f"{'robot':6} {'algorithm':13} {'wbc med':>8} {'pin med':>8} {'ratio':>6} {'wbc min':>8} {'pin min':>8} {'ratio':>6}  (µs)")
for robot in ["talos", "g1"]:
    for a in algos:
        d = target / f"criterion/dynamics/{a}/{robot}/new"
        ours = json.loads((d / "estimates.json").read_text())["median"]["point_estimate"] / 1000.0
        sample = json.loads((d / "sample.json").read_text())
        ours_min = min(t / n for t, n in zip(sample["times"], sample["iters"])) / 1000.0
        theirs = pin[robot]["algos"][a]
        print(
            f"{robot:6} {a:13} {ours:8.2f} {theirs['median_us']:8.2f} {ours / theirs['median_us']:6.2f}"
            f" {ours_min:8.2f} {theirs['min_us']:8.2f} {ours_min / theirs['min_us']:6.2f}"
        )
