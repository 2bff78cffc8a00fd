"""Build the system of a run and its static seated start (DESIGN.md §3: no start-up transient)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .body import Body
from .control.pid import JointPID
from .control.seat_plan import SeatPlan
from .elements.seat import Seat
from .models import ModelA, ModelV
from .params import ParameterError, SimulationConfig
from .posture import check_reachable, com_ik_fixed_ankle, posture_family
from .solve import output_grid
from .system import System
from .trajectory import make_trajectory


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
    seat_off_planned: float | None
    """Planned seat-off time of the CNS (model_v.seat_plan), s; None without a plan."""
    hip_x: float
    """x of the hip joint centre at t0 (where the seat is), m."""
    static_torque: np.ndarray
    """Net joint torques that hold the seated posture with the seat's share, N m."""
    family: tuple[np.ndarray, np.ndarray]
    """Ends of the seated posture family within the model-V limits, rad."""
    static_residual: float
    """Largest |state derivative| at t0 (0 for a static start; not 0 when a K_I is 0)."""


def _seat_plan(config: SimulationConfig, trajectory, seat_height: float, seat_force: float,
               hip_jy: np.ndarray):
    """The CNS's seat-off plan (issue 7), or None when it is off."""
    plan = config.model_v.seat_plan
    if not plan.enabled:
        return None
    t_off = trajectory.t_start + plan.seat_off_fraction * (trajectory.t_end - trajectory.t_start)
    if t_off - plan.unloading_duration < 0.0:
        raise ParameterError(
            f"model_v.seat_plan.unloading_duration must be <= the planned seat-off time "
            f"{t_off:.3f} s (the start is static), got {plan.unloading_duration:g}")
    kp = np.array(config.model_a.pid.kp)
    compliance = float(np.sum(hip_jy ** 2 / kp)) if np.all(kp > 0) else 0.0
    return SeatPlan(plan, t_off, config.model_a.seat, seat_height, seat_force, compliance)


def build(config: SimulationConfig, checks: bool = True) -> tuple[System, InitialState]:
    """The system and its static initial state for ``config``.

    ``checks=False`` (the tuner) skips the COMB reachability check and the posture-family report:
    an unreachable COMB stops the solve at a cushion's maximum deformation anyway.
    """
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
    family = posture_family(body_v, target, lo_v, hi_v, seated) if checks else (seated.q, seated.q)

    if checks:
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
        model_v.seat_plan = _seat_plan(config, trajectory, seat_height, seat_force, jy)
    system = System(model_v, model_a, pid, trajectory)
    x0 = system.layout.pack({model_v.name: np.concatenate([q0, np.zeros(3)]),
                             model_a.name: np.concatenate([q0, np.zeros(3)]),
                             pid.name: pid.integral_for(hold)})
    start_acc = float(np.abs(system.rhs(0.0, x0)).max())
    system.n_rhs = 0
    planned = model_v.seat_plan.seat_off_time if model_v.seat_plan is not None else None
    return system, InitialState(x0, q0, seated.residual, sag, seat_force, seat_height, planned, float(hip[0]),
                                hold, family, start_acc)
