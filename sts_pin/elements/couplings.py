"""The bond graph's translational and ground couplings (thesis §4.4, Figures 8-10, Table 3) and
the foot's rotational ground restraint (DESIGN.md §2), on :class:`~sts_pin.body.CompliantBody`
coordinates.

Coupling k joins the distal joint point of link k−1 (for GTC, k = 0: the ground point, the world
origin) to the origin of link k (foot, shank, thigh, HAT). Its deformation is
δ = p_lower − p_upper (world x, y) and the force of the lower link on the upper one is
F = C δ + R δ̇ per axis (Table 3); the lower link feels −F at its distal point. Rows are in the
order GTC, TC1 (ankle), TC2 (knee), TC3 (hip). The restraint adds τ = −K θ_foot − B ω_foot about z.
"""
from __future__ import annotations

import numpy as np

from ..params import CouplingParameters

_UP, _LO = np.arange(1, 4), np.arange(3)


class Couplings:
    """Forces, generalized forces and their partials of GTC and TC1-TC3 plus the restraint."""

    def __init__(self, body, params: CouplingParameters):
        self.body = body
        self.K = np.array(params.stiffness_matrix(), dtype=float)  # (4, 2) N/m
        self.B = np.array(params.damping_matrix(), dtype=float)    # (4, 2) N s/m
        self.kr = float(params.ground_rotation.stiffness)
        self.br = float(params.ground_rotation.damping)
        self.lengths = body.lengths[:3]

    def _kinematics(self, q, v):
        Q, V = q.reshape(4, 3), v.reshape(4, 3)
        X, th, Xd, w = Q[:, :2], Q[:, 2], V[:, :2], V[:, 2]
        s = self.lengths[:, None] * np.column_stack([np.cos(th[:3]), np.sin(th[:3])])
        sp = np.column_stack([-s[:, 1], s[:, 0]])  # ∂s/∂θ
        delta = -X.copy()
        delta[1:] += X[:3] + s
        rate = -Xd.copy()
        rate[1:] += Xd[:3] + w[:3, None] * sp
        return X, th, w, s, sp, delta, rate

    def forces(self, q, v) -> tuple[np.ndarray, np.ndarray]:
        """(F, δ): force of the lower link on the upper one (N) and deformation (m), 4×2 each,
        rows GTC, TC1, TC2, TC3."""
        _, _, _, _, _, delta, rate = self._kinematics(q, v)
        return self.K * delta + self.B * rate, delta

    def ground_moment(self, q, v, force0) -> float:
        """Moment of the ground on the foot about the world origin (GTC), N m (z)."""
        x0 = q[:2]
        return float(-self.kr * q[2] - self.br * v[2] + x0[0] * force0[1] - x0[1] * force0[0])

    def generalized(self, q, v) -> np.ndarray:
        """Generalized force of the couplings and the restraint on the 12 coordinates."""
        _, th, w, s, _, delta, rate = self._kinematics(q, v)
        F = self.K * delta + self.B * rate
        G = np.zeros((4, 3))
        G[:, :2] = F
        G[:3, :2] -= F[1:]
        G[:3, 2] -= s[:, 0] * F[1:, 1] - s[:, 1] * F[1:, 0]
        G[0, 2] -= self.kr * th[0] + self.br * w[0]
        return G.ravel()

    def partials(self, q, v) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(generalized force 12, ∂/∂q 12×12, ∂/∂v 12×12)."""
        _, th, w, s, sp, delta, rate = self._kinematics(q, v)
        K, B = self.K, self.B
        F = K * delta + B * rate
        k = np.arange(4)
        dFq, dFv = np.zeros((4, 2, 4, 3)), np.zeros((4, 2, 4, 3))
        for a in range(2):  # the two axes
            dFq[k, a, k, a], dFv[k, a, k, a] = -K[:, a], -B[:, a]
            dFq[_UP, a, _LO, a], dFv[_UP, a, _LO, a] = K[1:, a], B[1:, a]
        dFq[_UP, :, _LO, 2] = K[1:] * sp - B[1:] * (w[:3, None] * s)
        dFv[_UP, :, _LO, 2] = B[1:] * sp
        out = []
        for dF in (dFq, dFv):
            dG = np.zeros((4, 3, 4, 3))
            dG[:, :2] += dF
            dG[:3, :2] -= dF[1:]
            dG[:3, 2] -= s[:, 0, None, None] * dF[1:, 1] - s[:, 1, None, None] * dF[1:, 0]
            out.append(dG)
        dGq, dGv = out
        dGq[_LO, 2, _LO, 2] += np.sum(s * F[1:], axis=1)
        dGq[0, 2, 0, 2] -= self.kr
        dGv[0, 2, 0, 2] -= self.br
        G = np.zeros((4, 3))
        G[:, :2] = F
        G[:3, :2] -= F[1:]
        G[:3, 2] -= s[:, 0] * F[1:, 1] - s[:, 1] * F[1:, 0]
        G[0, 2] -= self.kr * th[0] + self.br * w[0]
        return G.ravel(), dGq.reshape(12, 12), dGv.reshape(12, 12)
