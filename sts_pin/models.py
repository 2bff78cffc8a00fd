"""Model-V (the CNS's virtual body) and model-A (the actual body) as components.

Each component has a unique ``name``, its ``state_labels`` and a derivative of
(t, its own state, its inputs); it never knows where it sits in the global state vector
(that is :mod:`sts_pin.system`'s job). Rigid mode: the joints are ideal revolutes, so the
translational couplings of Table 3 are not needed (they belong to the compliant mode).
"""
from __future__ import annotations

import numpy as np

from .body import Body
from .control.cns_pd import ComPD
from .elements.cushion import Cushion
from .elements.seat import Seat
from .params import JOINTS, ModelAParameters, ModelVParameters

_STATE_LABELS = tuple(f"q[{j}]" for j in JOINTS) + tuple(f"v[{j}]" for j in JOINTS)


class ModelV:
    """Virtual body: gravity, the COM PD (eq 44-45), learned damping R3 (eq 16), the model-V
    cushions (eq 17-20, Table 5) and, while seated, the planned hip height (seat plan, issue 7).
    Inputs: t, COMB position and velocity. Outputs: θ_V, ω_V."""

    name = "model_v"
    state_labels = _STATE_LABELS

    def __init__(self, body: Body, params: ModelVParameters):
        self.body = body
        self.params = params
        self.pd = ComPD(params)
        self.learned_damping = np.array(params.learned_damping, dtype=float)
        self._learned_damping = self.learned_damping.tolist()
        self.cushion = Cushion(params.limits, params.cushion)

    seat_plan = None
    """:class:`~sts_pin.control.seat_plan.SeatPlan` placing the hip while seated (set by build)."""

    def _hip_pd(self, q, v, t):
        """(F in N, gain, J_hip,y) of the seat plan's hip PD, or None when it is off."""
        plan = self.seat_plan
        if plan is None or t >= plan.t_end:
            return None
        y, jy = self.body.hip_height_jacobian(q)
        force, gain = plan.force(t, y, float(jy @ v))
        return force, gain, jy

    def torque(self, q, v, comb, comb_vel, t=0.0):
        """Joint torques (N m) acting on model-V, and the PD force T_d (N)."""
        tau, force = self._torque_values(*(np.asarray(a, dtype=float) for a in (q, v, comb, comb_vel)), t)
        return np.array(tau), np.array(force)

    def _torque_values(self, q, v, comb, comb_vel, t):
        """:meth:`torque` as lists of floats (the rhs's path): per joint in scalar arithmetic,
        the same operations in the same order as :meth:`acceleration_partials`."""
        cx, cy, J = self.body.com_values(q)
        vx, vy = (J @ v).tolist()
        fx, fy = self.pd.force_values(comb.tolist(), comb_vel.tolist(), cx, cy, vx, vy)
        vs = v.tolist()
        cushion = self.cushion.torque_values(q.tolist(), vs)
        tau = [jf - d * w + c for jf, d, w, c in
               zip((J.T @ np.array([fx, fy])).tolist(), self._learned_damping, vs, cushion)]
        hip = self._hip_pd(q, v, t)
        if hip is not None:
            f = hip[0]
            tau = [ti + jy * f for ti, jy in zip(tau, hip[2].tolist())]
        return tau, (fx, fy)

    def acceleration(self, q, v, comb, comb_vel, t=0.0) -> np.ndarray:
        return self.body.aba(q, v, np.array(self._torque_values(q, v, comb, comb_vel, t)[0]))

    def acceleration_partials(self, q, v, comb, comb_vel, t=0.0):
        """(∂q̈/∂q, ∂q̈/∂v) of model-V."""
        body = self.body
        com, J = body.com_jacobian(q)
        force = self.pd.force(comb, comb_vel, com, J @ v)
        cushion, dc_dq, dc_dv = self.cushion.torque_and_partials(q, v)
        tau = J.T @ force - self.learned_damping * v + cushion
        kp, kd = self.pd.stiffness, self.pd.damping
        dforce_dq = -kp * J - kd * body.com_velocity_dq(q, v)
        dtau_dq = body.com_force_dq(q, force) + J.T @ dforce_dq + np.diag(dc_dq)
        dtau_dv = -kd * (J.T @ J) + np.diag(dc_dv - self.learned_damping)
        hip = self._hip_pd(q, v, t)
        if hip is not None:
            f, gain, jy = hip
            plan = self.seat_plan
            tau = tau + jy * f
            dvy_dq = body.hip_velocity_dq(q, v)[1]
            df_dq = -gain * (plan.stiffness * jy + plan.damping * dvy_dq)
            dtau_dq = dtau_dq + body.hip_force_dq(q, np.array([0.0, f])) + np.outer(jy, df_dq)
            dtau_dv = dtau_dv - gain * plan.damping * np.outer(jy, jy)
        da_dq, da_dv, minv = body.aba_derivatives(q, v, tau)
        return da_dq + minv @ dtau_dq, da_dv + minv @ dtau_dv


class ModelA:
    """Actual body: the PID torque τ_CR (input), physiological damping (§6.1), the model-A
    cushions (eq 29-31, Table 5) and the seat under the hip joint centre. Outputs: θ_A, ω_A, the
    net joint torque (eq 29-31) and the seat force."""

    name = "model_a"
    state_labels = _STATE_LABELS

    def __init__(self, body: Body, params: ModelAParameters, seat: Seat | None):
        self.body = body
        self.params = params
        self.damping = np.array(params.physiological_damping, dtype=float)
        self._damping = self.damping.tolist()
        self.cushion = Cushion(params.limits, params.cushion)
        self.seat = seat

    def net_torque(self, q, v, tau_pid) -> np.ndarray:
        """Net joint torque (eq 29-31): τ_CR − R_phys ω_A + cushion, N m."""
        return np.array(self._net_torque_values(*(np.asarray(a, dtype=float).tolist() for a in (q, v, tau_pid))))

    def _net_torque_values(self, q: list, v: list, tau_pid: list) -> list[float]:
        """:meth:`net_torque` of lists of floats, per joint (numpy's order of operations)."""
        cushion = self.cushion.torque_values(q, v)
        return [tp - d * w + c for tp, d, w, c in zip(tau_pid, self._damping, v, cushion)]

    def seat_force(self, q, v):
        """Vertical seat force (N), its partials (∂F/∂y, ∂F/∂ẏ) and the hip's (x, y) Jacobian."""
        if self.seat is None:
            return 0.0, 0.0, 0.0, None
        point, J = self.body.hip_jacobian(q)
        force, df_dy, df_dvy = self.seat.force(point[1], J[1] @ v)
        return force, df_dy, df_dvy, J

    def acceleration(self, q, v, tau_pid) -> np.ndarray:
        return self.seat_and_acceleration(q, v, self.net_torque(q, v, tau_pid))[1]

    def net_torque_series(self, Q, V, TAU) -> np.ndarray:
        """:meth:`net_torque` at many times (n × 3 each), the same numbers (the observer's path;
        a few times, as a peak search asks, go one by one in floats, cheaper there)."""
        if len(Q) <= 4:
            return np.array([self._net_torque_values(q, v, tau) for q, v, tau in
                             zip(Q.tolist(), V.tolist(), np.asarray(TAU).tolist())]).reshape(len(Q), 3)
        return TAU - self.damping * V + self.cushion.torque_series(Q, V)

    def seat_and_acceleration(self, q, v, net) -> tuple[float, np.ndarray]:
        """(seat force in N, acceleration in rad/s²) under the net torque ``net`` (N m) plus the
        seat's J_hip,yᵀ F."""
        force, tau = 0.0, net
        if self.seat is not None:
            y, jy = self.body.hip_height_jacobian(q)
            force = self.seat.force(y, float(jy @ v))[0]
            if force:
                tau = net + jy * force
        return force, self.body.aba(q, v, tau)

    def observe(self, q, v, tau_pid) -> tuple[np.ndarray, float, np.ndarray]:
        """(net joint torque, seat force, acceleration) in one pass, the numbers of
        :meth:`net_torque`, :meth:`seat_force` and :meth:`acceleration`."""
        net = self.net_torque(q, v, tau_pid)
        return (net, *self.seat_and_acceleration(q, v, net))

    def acceleration_partials(self, q, v, tau_pid):
        """(∂q̈/∂q, ∂q̈/∂v, ∂q̈/∂τ_CR = M⁻¹) of model-A."""
        body = self.body
        cushion, dc_dq, dc_dv = self.cushion.torque_and_partials(q, v)
        tau = tau_pid - self.damping * v + cushion
        dtau_dq = np.diag(dc_dq)
        dtau_dv = np.diag(dc_dv - self.damping)
        force, df_dy, df_dvy, J = self.seat_force(q, v)
        if force:
            jy = J[1]
            tau = tau + jy * force
            dvy_dq = body.hip_velocity_dq(q, v)[1]
            dtau_dq = dtau_dq + body.hip_force_dq(q, np.array([0.0, force])) \
                + np.outer(jy, df_dy * jy + df_dvy * dvy_dq)
            dtau_dv = dtau_dv + df_dvy * np.outer(jy, jy)
        da_dq, da_dv, minv = body.aba_derivatives(q, v, tau)
        return da_dq + minv @ dtau_dq, da_dv + minv @ dtau_dv, minv
