"""Cross-check of the C++ ProxQP harness with the proxsuite wheel's own Python module.

Replays one export file (wbc-sim export-qp) level by level through proxsuite.proxqp.dense.QP
with the settings of solvers.cpp (init, then update + WARM_START_WITH_PREVIOUS_RESULT; zero
equality rows left out; infinite bounds as ±1e20), once with update()'s default
update_preconditioner=False and once with True, and prints iterations, failures, the largest
difference from the controller's solution and ProxQP's own run_time (not interleaved: a check
of behaviour, not a timing).

    .deps/solvers-venv/bin/python bench/solvers/proxqp_check.py out/qp/talos_walk.json [EPS_ABS]
"""

import json
import sys

import numpy as np
import proxsuite


def arrays(q):
    n = q["n"]
    h = np.array(q["H"]).reshape(n, n)
    a = np.array(q["A"]).reshape(q["m_eq"], n)
    c = np.array(q["C"]).reshape(q["m_in"], n)
    b = np.array(q["b"])
    keep = [i for i in range(q["m_eq"]) if not (b[i] == 0 and not a[i].any())]
    lo = np.array([v if v is not None else -1e20 for v in q["l"]])
    up = np.array([v if v is not None else 1e20 for v in q["u"]])
    return h, np.array(q["g"]), a[keep], b[keep], c, lo, up


def main():
    path = sys.argv[1]
    eps = float(sys.argv[2]) if len(sys.argv) > 2 else 1e-5
    doc = json.load(open(path))
    solved = proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED
    for update_preconditioner in (False, True):
        for level in range(doc["levels"]):
            qps = [q for q in doc["qps"] if q["level"] == level]
            first = arrays(qps[0])
            qp = proxsuite.proxqp.dense.QP(qps[0]["n"], first[2].shape[0], qps[0]["m_in"])
            qp.settings.eps_abs = eps
            qp.settings.eps_rel = 0.0
            qp.settings.compute_timings = True
            iters, times, diffs, fails = [], [], [], 0
            for i, q in enumerate(qps):
                if i == 0:
                    qp.init(*arrays(q))
                else:
                    qp.update(*arrays(q), update_preconditioner=update_preconditioner)
                qp.solve()
                qp.settings.initial_guess = (
                    proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
                )
                iters.append(qp.results.info.iter)
                times.append(qp.results.info.run_time)
                if qp.results.info.status == solved:
                    diffs.append(np.abs(qp.results.x - np.array(q["x"])).max())
                else:
                    fails += 1
            print(
                f"{doc['scenario']} level {level} eps_abs {eps:g} "
                f"update_preconditioner={update_preconditioner}: iterations median "
                f"{np.median(iters):.0f} max {max(iters)}, failures {fails}/{len(qps)}, "
                f"max |x - x_controller| {max(diffs) if diffs else float('nan'):.2e}, "
                f"run_time median {np.median(times):.1f} us"
            )


if __name__ == "__main__":
    main()
