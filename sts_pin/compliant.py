"""Model-V and model-A with the bond graph's compliant joints (``joints = "compliant"``; thesis
§4.3-4.4, eq 39-59, Tables 3-4; DESIGN.md §2, §4).

Each link is a planar body of its own (:class:`~sts_pin.body.CompliantBody`), held to its
neighbours by the translational couplings TC1-TC3, to the ground by GTC and the rotational
ground restraint (:mod:`sts_pin.elements.couplings`). Everything that acts about a joint in rigid
mode (the CRC cushions, the PID torque, physiological and learned damping) acts here on the
relative angle φ = θ_upper − θ_lower as equal and opposite torques on the two links: the
generalized force Dᵀτ. The COM PD of model-V pulls every link's COM by its mass share (eq 44,
Jᵀ_com F); the seat pushes up at model-A's hip point (the HAT's origin), the seat plan places
model-V's. The models expose the same signals as the rigid ones: the relative angles and rates,
which feed the PIDs exactly as in rigid mode.
"""
from __future__ import annotations

import numpy as np

from .body import CompliantBody
from .control.cns_pd import ComPD
from .elements.couplings import Couplings
from .elements.cushion import Cushion
from .elements.seat import Seat
from .params import ModelAParameters, ModelVParameters

_REACTION_ORDER = np.array([1, 2, 3, 0])  # coupling rows (GTC, TC1-3) → ankle, knee, hip, ground


def _labels(body: CompliantBody) -> tuple[str, ...]:
    return tuple(f"q[{c}]" for c in body.labels) + tuple(f"v[{c}]" for c in body.labels)


class _Compliant:
    compliant = True
    name = ""

    def __init__(self, body: CompliantBody, couplings):
        self.body = body
        self.couplings = Couplings(body, couplings)
        self.state_labels = _labels(body)
        self.angle_map = body.D
        """φ = D q: the relative joint angles (ankle, knee, hip) of the coordinates."""
        self._hat_y = body.labels.index("hat_y")

    def reactions(self, q, v) -> tuple[np.ndarray, float, np.ndarray]:
        """(forces 4×2 N, ground moment about GTC N m, deformations 4×2 m), rows ankle, knee,
        hip, ground; the force of the link below on the link above, world axes."""
        F, delta = self.couplings.forces(q, v)
        moment = self.couplings.ground_moment(q, v, F[0])
        return F[_REACTION_ORDER], moment, delta[_REACTION_ORDER]

    def _finish(self, q, v, force, dq, dv):
        """(∂q̈/∂q, ∂q̈/∂v, M⁻¹) from the generalized force and its partials."""
        da_dq, da_dv, minv = self.body.aba_derivatives(q, v, force)
        return da_dq + minv @ dq, da_dv + minv @ dv, minv


class CompliantModelV(_Compliant):
    """Model-V on compliant joints: gravity, the COM PD (eq 44-45), learned damping R3 (eq 16),
    the model-V cushions and the seat plan on the hip, plus the couplings.
    Inputs: COMB position and velocity, t. State outputs: θ_V, ω_V (relative)."""

    name = "model_v"
    seat_plan = None

    def __init__(self, body: CompliantBody, params: ModelVParameters):
        super().__init__(body, params.couplings)
        self.params = params
        self.pd = ComPD(params)
        self.learned_damping = np.array(params.learned_damping, dtype=float)
        self.cushion = Cushion(params.limits, params.cushion)

    def _hip(self, q, v, t):
        plan = self.seat_plan
        if plan is None or t >= plan.t_end:
            return None
        return plan.force(t, q[self._hat_y], v[self._hat_y])

    def force(self, q, v, comb, comb_vel, t=0.0) -> np.ndarray:
        """Generalized force on the 12 coordinates, gravity excluded."""
        D = self.body.D
        phi, dphi = D @ q, D @ v
        com, J, _ = self.body.com_jacobian(q)
        F = self.pd.force(comb, comb_vel, com, J @ v)
        tau = self.cushion.torque(phi, dphi) - self.learned_damping * dphi
        out = D.T @ tau + J.T @ F + self.couplings.generalized(q, v)
        hip = self._hip(q, v, t)
        if hip is not None:
            out[self._hat_y] += hip[0]
        return out

    def acceleration(self, q, v, comb, comb_vel, t=0.0):
        return self.body.aba(q, v, self.force(q, v, comb, comb_vel, t))

    def acceleration_partials(self, q, v, comb, comb_vel, t=0.0):
        body, D = self.body, self.body.D
        phi, dphi = D @ q, D @ v
        com, J, s = body.com_jacobian(q)
        F = self.pd.force(comb, comb_vel, com, J @ v)
        cushion, dc_dq, dc_dv = self.cushion.torque_and_partials(phi, dphi)
        G, dGq, dGv = self.couplings.partials(q, v)
        kp, kd = self.pd.stiffness, self.pd.damping
        w = body.weights
        omega = v[2::3]
        dJv = np.zeros((2, 4, 3))  # ∂(J v)/∂q: only the angles, w_i ω_i (−s_i)
        dJv[:, :, 2] = -(w * omega)[None, :] * s.T
        dJv = dJv.reshape(2, 12)
        dF_dq = -kp * J - kd * dJv
        dq = D.T @ (dc_dq[:, None] * D) + J.T @ dF_dq + dGq
        ang = np.arange(2, 12, 3)
        dq[ang, ang] -= w * (s @ F)
        dv = D.T @ ((dc_dv - self.learned_damping)[:, None] * D) - kd * (J.T @ J) + dGv
        force = D.T @ (cushion - self.learned_damping * dphi) + J.T @ F + G
        hip = self._hip(q, v, t)
        if hip is not None:
            f, gain = hip
            h = self._hat_y
            force[h] += f
            dq[h, h] -= gain * self.seat_plan.stiffness
            dv[h, h] -= gain * self.seat_plan.damping
        return self._finish(q, v, force, dq, dv)[:2]


class CompliantModelA(_Compliant):
    """Model-A on compliant joints: the PID torque τ_CR (input), physiological damping, the
    model-A cushions, the seat under the hip point and the couplings. State outputs: θ_A, ω_A
    (relative); the net joint torque is that of eq 29-31 on the relative angles."""

    name = "model_a"

    def __init__(self, body: CompliantBody, params: ModelAParameters, seat: Seat | None):
        super().__init__(body, params.couplings)
        self.params = params
        self.damping = np.array(params.physiological_damping, dtype=float)
        self.cushion = Cushion(params.limits, params.cushion)
        self.seat = seat

    def net_torque(self, phi, dphi, tau_pid) -> np.ndarray:
        """Net joint torque (eq 29-31) on the relative angles: τ_CR − R_phys φ̇ + cushion, N m."""
        return tau_pid - self.damping * dphi + self.cushion.torque(phi, dphi)

    def seat_force(self, q, v):
        """Vertical seat force on the HAT's origin (the hip point), N, and (∂F/∂y, ∂F/∂ẏ)."""
        if self.seat is None:
            return 0.0, 0.0, 0.0
        return self.seat.force(q[self._hat_y], v[self._hat_y])

    def force(self, q, v, tau_pid) -> np.ndarray:
        D = self.body.D
        out = D.T @ self.net_torque(D @ q, D @ v, tau_pid) + self.couplings.generalized(q, v)
        out[self._hat_y] += self.seat_force(q, v)[0]
        return out

    def acceleration(self, q, v, tau_pid):
        return self.body.aba(q, v, self.force(q, v, tau_pid))

    def acceleration_partials(self, q, v, tau_pid):
        D = self.body.D
        phi, dphi = D @ q, D @ v
        cushion, dc_dq, dc_dv = self.cushion.torque_and_partials(phi, dphi)
        G, dGq, dGv = self.couplings.partials(q, v)
        dq = D.T @ (dc_dq[:, None] * D) + dGq
        dv = D.T @ ((dc_dv - self.damping)[:, None] * D) + dGv
        force = D.T @ (tau_pid - self.damping * dphi + cushion) + G
        f, df_dy, df_dvy = self.seat_force(q, v)
        h = self._hat_y
        force[h] += f
        dq[h, h] += df_dy
        dv[h, h] += df_dvy
        da_dq, da_dv, minv = self._finish(q, v, force, dq, dv)
        return da_dq, da_dv, minv @ D.T
