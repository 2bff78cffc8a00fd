"""Build the system, find the static seated start, integrate, and label the results."""
from __future__ import annotations

import time as _time
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from .body import Body
from .control.pid import JointPID
from .elements.seat import Seat
from .models import ModelA, ModelV
from .params import JOINTS, ParameterError, SimulationConfig
from .posture import check_reachable, com_ik_fixed_ankle, posture_family
from .results import (UNLOADED_FORCE, Result, intervals, peak_torques, sit_to_stand_events)
from .system import System
from .trajectory import make_trajectory


class SimulationError(RuntimeError):
    """The solve failed; the message names the time and the cause."""

    def __init__(self, message: str, time: float):
        super().__init__(message)
        self.time = time


@dataclass
class InitialState:
    x: np.ndarray
    q: np.ndarray
    """Seated posture of both models, rad."""
    ik_residual: float
    """|COM-V(q) − (COMB(t0) − sag)|, m."""
    pd_sag: float
    """Static sag of COM-V below COMB(t0), M g / C_P, m."""
    seat_force: float
    seat_height: float | None
    hip_x: float
    """x of the hip joint centre at t0 (where the seat is), m."""
    static_torque: np.ndarray
    """Net joint torques that hold the seated posture with the seat's share, N m."""
    family: tuple[np.ndarray, np.ndarray]
    """Ends of the seated posture family within the model-V limits, rad."""
    static_residual: float
    """Largest |state derivative| at t0 (0 for a static start; not 0 when a K_I is 0)."""


def build(config: SimulationConfig) -> tuple[System, InitialState]:
    """The system and its static initial state for ``config``."""
    trajectory = make_trajectory(config.trajectory, config.trajectory_csv)
    body_v, body_a = Body(config.body), Body(config.body)
    model_v = ModelV(body_v, config.model_v)
    pid = JointPID(config.model_a.pid)
    if config.model_v.com_stiffness <= 0:
        raise ParameterError("model_v.com_stiffness must be > 0 for a static seated start")

    lo_v, hi_v = model_v.cushion.lower, model_v.cushion.upper
    comb0 = np.array(trajectory(0.0)[:2])
    weight = body_v.total_mass * config.body.gravity
    sag = model_v.pd.static_sag(weight)
    target = comb0 - np.array([0.0, sag])
    ankle = np.radians(config.initial.ankle_deg)
    if not (lo_v[0] <= ankle <= hi_v[0]):
        raise ParameterError(f"initial.ankle_deg must lie within the model-V ankle limits "
                             f"[{np.degrees(lo_v[0]):g}, {np.degrees(hi_v[0]):g}] deg, got {config.initial.ankle_deg:g}")
    seated = com_ik_fixed_ankle(body_v, target, ankle, lo_v, hi_v)
    if seated.residual > 1e-6:
        raise ParameterError(
            f"initial.ankle_deg = {config.initial.ankle_deg:g}: no seated posture within the model-V "
            f"limits puts the COM on COMB(t0) (closest {seated.residual * 1e3:.1f} mm)")
    family = posture_family(body_v, target, lo_v, hi_v, seated)

    grid = output_grid(config)
    comb = trajectory.sample(grid)[:, :2]
    dmax = model_v.cushion.max_deformation
    check_reachable(body_v, grid, comb, lo_v - dmax, hi_v + dmax, seated.q)

    q0 = seated.q
    model_a = ModelA(body_a, config.model_a, seat=None)
    hold = body_a.gravity_torque(q0) - model_a.cushion.torque(q0, np.zeros(3))
    seat_force, seat_height = 0.0, None
    hip, J = body_a.hip_jacobian(q0)
    if config.model_a.seat.enabled:
        jy = J[1]
        seat_force = max(0.0, float(jy @ hold) / float(jy @ jy))
        seat_height = float(hip[1] + seat_force / config.model_a.seat.stiffness)
        model_a.seat = Seat(config.model_a.seat, seat_height)
        hold = hold - jy * seat_force
    system = System(model_v, model_a, pid, trajectory)
    x0 = system.layout.pack({model_v.name: np.concatenate([q0, np.zeros(3)]),
                             model_a.name: np.concatenate([q0, np.zeros(3)]),
                             pid.name: pid.integral_for(hold)})
    start_acc = float(np.abs(system.rhs(0.0, x0)).max())
    system.n_rhs = 0
    return system, InitialState(x0, q0, seated.residual, sag, seat_force, seat_height, float(hip[0]),
                                hold, family, start_acc)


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


def simulate(config: SimulationConfig | None = None) -> Result:
    """Run one sit-to-stand and return its labelled :class:`~sts_pin.results.Result`."""
    config = config or SimulationConfig()
    system, init = build(config)
    sol, stats = solve(system, init.x, config)
    return _label(system, init, sol, stats, config)


def _label(system: System, init: InitialState, sol, stats: dict, config: SimulationConfig) -> Result:
    t = sol.t
    X = sol.y.T
    parts = system.unpack(sol.y)
    qv, vv, qa, va, z = (parts[k].T for k in ("q_v", "v_v", "q_a", "v_a", "integral"))
    mv, ma, pid = system.model_v, system.model_a, system.pid
    n = t.size
    tau_pid, tau_net = np.empty((n, 3)), np.empty((n, 3))
    comb, com_v, com_a, com_a_vel, grf = (np.empty((n, 2)) for _ in range(5))
    seat_force, moment = np.empty(n), np.empty(n)
    for k in range(n):
        c = system.trajectory(float(t[k]))
        comb[k] = c[:2]
        com_v[k] = mv.body.com(qv[k])
        c_a, J_a = ma.body.com_jacobian(qa[k])
        com_a[k], com_a_vel[k] = c_a, J_a @ va[k]
        tau_pid[k] = pid.output(z[k], qv[k], vv[k], qa[k], va[k])
        tau_net[k] = ma.net_torque(qa[k], va[k], tau_pid[k])
        seat_force[k] = ma.seat_force(qa[k], va[k])[0]
        acc = ma.acceleration(qa[k], va[k], tau_pid[k])
        grf[k], moment[k] = ma.body.ground_reaction(qa[k], va[k], acc, seat_force[k])
    loaded = grf[:, 1] >= UNLOADED_FORCE
    cop_x = np.where(loaded, moment / np.where(loaded, grf[:, 1], 1.0), np.nan)
    heel = ma.body.ankle_position[0] + config.foot.heel_behind_ankle
    result = Result(
        time=t, state_labels=list(system.layout.labels), states=X,
        angles_v=qv, angles_a=qa, rates_v=vv, rates_a=va, tau_pid=tau_pid, tau_net=tau_net,
        power_pid=tau_pid * va, power_net=tau_net * va, comb=comb, com_v=com_v, com_a=com_a,
        com_a_vel=com_a_vel, seat_force=seat_force, grf=grf, cop_x=cop_x,
        cushion_v=mv.cushion.fraction(qv), cushion_a=ma.cushion.fraction(qa))
    result.summary = _summary(result, init, stats, config, heel, loaded)
    return result


def _summary(r: Result, init: InitialState, stats, config: SimulationConfig, heel: float, loaded) -> dict:
    t = r.time
    mass = config.body.subject_mass
    outside_behind = loaded & (r.cop_x > heel)
    outside_ahead = loaded & (r.cop_x < 0.0)
    track = np.degrees(np.abs(r.angles_v - r.angles_a)).max(axis=0)
    com_err = np.hypot(*(r.com_a - r.comb).T)
    deg = np.degrees
    lo_v, hi_v = init.family
    return {
        "model": "HAT on one leg of a %.1f kg subject (Table 1 masses are Dumas 2007 fractions); "
                 "rigid joints, foot fixed at GTC" % mass,
        "convention": "x posterior, y up; angles relative about z, CCW positive; standing = ankle 90, "
                      "knee 0, hip 0 deg; positive torque = ankle dorsiflexion, knee extension, hip flexion",
        "peak_net_torque": peak_torques(t, r.tau_net, mass),
        "peak_pid_torque": peak_torques(t, r.tau_pid, mass),
        "max_tracking_error_deg": dict(zip(JOINTS, track.tolist())),
        "max_com_tracking_error_m": float(com_err.max()),
        "max_cushion_fraction": {
            "model_v": dict(zip(JOINTS, r.cushion_v.max(axis=0).tolist())),
            "model_a": dict(zip(JOINTS, r.cushion_a.max(axis=0).tolist()))},
        "events": sit_to_stand_events(t, r.com_a, r.com_a_vel, r.seat_force, r.angles_a,
                                      config.model_a.seat.enabled),
        "centre_of_pressure": {
            "foot_toe_x_m": 0.0, "foot_heel_x_m": heel,
            "behind_heel_intervals": intervals(t, outside_behind),
            "ahead_of_toe_intervals": intervals(t, outside_ahead),
            "unloaded_intervals": intervals(t, ~loaded),
            "max_cop_x_m": float(np.nanmax(r.cop_x)) if loaded.any() else None,
            "min_cop_x_m": float(np.nanmin(r.cop_x)) if loaded.any() else None,
            "note": "the thesis's foot is welded to the ground; a real foot would tip whenever the "
                    "centre of pressure leaves [toe, heel]"},
        "initial": {
            "posture_deg": dict(zip(JOINTS, deg(init.q).tolist())),
            "ik_residual_m": init.ik_residual,
            "pd_sag_m": init.pd_sag,
            "static_net_torque_N_m": dict(zip(JOINTS, init.static_torque.tolist())),
            "seat_force_N": init.seat_force,
            "static_residual": init.static_residual,
            "posture_family_deg": {"lowest_ankle": dict(zip(JOINTS, deg(lo_v).tolist())),
                                   "highest_ankle": dict(zip(JOINTS, deg(hi_v).tolist()))}},
        "final_posture_deg": dict(zip(JOINTS, deg(r.angles_a[-1]).tolist())),
        "seat": {"enabled": config.model_a.seat.enabled, "height_m": init.seat_height,
                 "x_m": init.hip_x},
        "foot": {"toe_x_m": 0.0, "ankle_x_m": config.body.link("foot").length, "heel_x_m": heel},
        "solver": stats,
        "parameters": config.to_dict(),
    }

