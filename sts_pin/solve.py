"""Integrate a built system with scipy's ``solve_ivp``; every failure raises with its time."""
from __future__ import annotations

import time as _time

import numpy as np
from scipy.integrate import solve_ivp

from .params import SimulationConfig
from .system import System


class SimulationError(RuntimeError):
    """The solve failed; the message names the time and the cause."""

    def __init__(self, message: str, time: float):
        super().__init__(message)
        self.time = time


def output_grid(config: SimulationConfig) -> np.ndarray:
    n = int(round(config.solver.t_end / config.solver.dt))
    grid = np.linspace(0.0, n * config.solver.dt, n + 1)
    return grid[grid <= config.solver.t_end + 1e-12]


def solve(system: System, x0: np.ndarray, config: SimulationConfig):
    """Integrate with ``solve_ivp``; raise :class:`SimulationError` on any failure."""
    s = config.solver
    grid = output_grid(config)

    def limit(t, x):
        return system.limit_margin(t, x)
    limit.terminal = True
    limit.direction = -1

    jac = system.jacobian if s.analytic_jacobian and s.method in ("LSODA", "BDF", "Radau") else None
    system.n_rhs = system.n_jac = 0
    start = _time.perf_counter()
    with np.errstate(all="ignore"):
        sol = solve_ivp(system.rhs, (0.0, grid[-1]), x0, method=s.method, t_eval=grid, jac=jac,
                        rtol=s.rtol, atol=s.atol, events=limit)
    wall = _time.perf_counter() - start
    if sol.status == 1:
        t_hit = float(sol.t_events[0][0])
        model, joint, frac = system.worst_cushion(sol.y_events[0][0])
        raise SimulationError(
            f"{model} {joint} cushion reached its maximum permissible deformation (Table 5) at "
            f"t = {t_hit:.4f} s; the motion is infeasible for these parameters", t_hit)
    if sol.status != 0:
        t_fail = float(sol.t[-1]) if sol.t.size else 0.0
        raise SimulationError(f"solver {s.method} failed at t = {t_fail:.4f} s: {sol.message}", t_fail)
    bad = ~np.all(np.isfinite(sol.y), axis=0)
    if bad.any():
        t_bad = float(sol.t[np.argmax(bad)])
        raise SimulationError(f"solver {s.method} produced non-finite states at t = {t_bad:.4f} s", t_bad)
    if sol.t.size != grid.size:
        t_last = float(sol.t[-1]) if sol.t.size else 0.0
        raise SimulationError(f"solver {s.method} stopped early at t = {t_last:.4f} s", t_last)
    stats = {"method": s.method, "rtol": s.rtol, "atol": s.atol,
             "analytic_jacobian": jac is not None, "nfev": system.n_rhs,
             "njev": system.n_jac if jac is not None else int(sol.njev), "nlu": int(sol.nlu),
             "solver_nfev": int(sol.nfev), "wall_seconds": wall}
    return sol, stats
