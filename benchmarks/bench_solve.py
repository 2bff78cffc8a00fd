"""Time the default 4 s sit-to-stand: ``python benchmarks/bench_solve.py [--repeats N]``.

For each scipy method, with the analytic Jacobian and with scipy's finite differences, reports
the median solve time over N runs (default 7), the rhs and Jacobian evaluations counted by
the system itself (scipy's BDF/Radau ``nfev`` leaves out the calls their finite-difference
Jacobian makes), microseconds per rhs call, and the accuracy against a tight reference
(max |Δθ_A| in degrees). Writes ``benchmarks/results.json`` too.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import timeit
from pathlib import Path

import numpy as np

import sts_pin
from sts_pin.simulate import build, solve


def run(method: str, analytic: bool, repeats: int, seat: bool = True):
    config = sts_pin.with_seat(sts_pin.SimulationConfig(), seat)
    config = config.replace(solver=dataclasses.replace(config.solver, method=method,
                                                       analytic_jacobian=analytic))
    system, init = build(config)
    times, stats = [], None
    for _ in range(repeats):
        sol, stats = solve(system, init.x, config)
        times.append(stats["wall_seconds"])
    return sol, stats, statistics.median(times), system, init


def us_per_call(fn, *args, number=2000) -> float:
    return min(timeit.repeat(lambda: fn(*args), number=number, repeat=5)) / number * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()

    tight = sts_pin.SimulationConfig()
    tight = tight.replace(solver=dataclasses.replace(tight.solver, method="Radau", rtol=1e-10, atol=1e-10))
    system_ref, init_ref = build(tight)
    reference, _ = solve(system_ref, init_ref.x, tight)
    q_ref = np.degrees(system_ref.unpack(reference.y)["q_a"])

    rows = []
    for method in ("LSODA", "BDF", "Radau"):
        for analytic in (True, False):
            sol, stats, median, system, init = run(method, analytic, args.repeats)
            q = np.degrees(system.unpack(sol.y)["q_a"])
            x_mid = sol.y[:, len(sol.t) // 2]
            rows.append({
                "method": method, "jacobian": "analytic" if analytic else "finite-difference",
                "median_solve_s": median, "nfev": stats["nfev"], "njev": stats["njev"],
                "us_per_rhs": us_per_call(system.rhs, 2.0, x_mid),
                "us_per_jacobian": us_per_call(system.jacobian, 2.0, x_mid, number=500),
                "max_angle_error_deg": float(np.abs(q - q_ref).max()),
            })
    print(f"default 4 s run (seat on, rtol = atol = 1e-6), median of {args.repeats} solves")
    print(f"{'method':6s} {'jacobian':17s} {'solve s':>8s} {'nfev':>6s} {'njev':>5s} "
          f"{'us/rhs':>7s} {'us/jac':>7s} {'err deg':>8s}")
    for r in rows:
        print(f"{r['method']:6s} {r['jacobian']:17s} {r['median_solve_s']:8.4f} {r['nfev']:6d} "
              f"{r['njev']:5d} {r['us_per_rhs']:7.1f} {r['us_per_jacobian']:7.1f} {r['max_angle_error_deg']:8.4f}")
    out = Path(__file__).with_name("results.json")
    out.write_text(json.dumps({"repeats": args.repeats, "rows": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
