"""docs/tutorial.md, step 8: Romeo's balancing controller from Python. It compiles the task file
(with the checks of `wbc-compile`), runs one tick of the controller at the initial posture, then
the closed loop in MuJoCo (the scenario `wbc-sim run` runs) and prints its metrics.

    python docs/tutorial/romeo.py [--short]      (from the repository root)
"""
import sys

import numpy as np

import wbc


def main(short: bool) -> wbc.ScenarioResult:
    # 1. Compile the task file: a mistake raises wbc.CompileError with every diagnostic.
    program = wbc.compile("docs/tutorial/romeo_balance.toml")

    # 2. One tick at the initial posture (half-sitting, soles flat): the feet carry the weight.
    ctl = wbc.Controller(program)
    q, v = program.initial_q, np.zeros(ctl.nv)
    if not ctl.step(q, v):
        raise RuntimeError(ctl.error)
    fz = sum(ctl.contact_wrench(ctl.contact(f))[2] for f in ("left_foot", "right_foot"))
    print(f"first tick: feet carry {fz:.1f} N of {program.mass * 9.81:.1f} N")

    # 3. The closed loop in MuJoCo, and its balancing metrics against the scenario's criteria.
    result = wbc.run_scenario("docs/tutorial/romeo_stand_sway.toml", short=short)
    print(result.text)
    failed = [c for c in result.criteria if not c[3]]
    if failed:
        raise RuntimeError(f"criteria failed: {failed}")
    print(f"every criterion holds over {result.metrics['simulated']:.1f} s")
    return result


if __name__ == "__main__":
    main("--short" in sys.argv)
