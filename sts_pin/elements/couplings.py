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

_ROWS_X, _ROWS_Y = np.array([2, 4, 6]), np.array([3, 5, 7])  # (x, y) rows of TC1-TC3 in δ
_ANGLES = np.array([2, 5, 8])  # angle coordinates of foot, shank, thigh (the lower links)


def _incidence() -> np.ndarray:
    """The constant part of δ (8 = 4 couplings × (x, y)) over the 12 coordinates."""
    A = np.zeros((8, 12))
    for k in range(4):
        for axis in range(2):
            A[2 * k + axis, 3 * k + axis] = -1.0
            if k:
                A[2 * k + axis, 3 * (k - 1) + axis] = 1.0
    return A


class Couplings:
    """Forces, generalized forces and their partials of GTC and TC1-TC3 plus the restraint.

    δ = A q + the lower links' distal offsets s = R(θ)(L, 0) (rows of TC1-TC3), with A constant;
    δ̇ = A v + ω (∂s/∂θ); the generalized force is −Aᵀ F plus, on each lower link's angle, the
    moment −s × F of its coupling force, plus the restraint on the foot's angle.
    """

    def __init__(self, body, params: CouplingParameters):
        self.body = body
        self.K = np.array(params.stiffness_matrix(), dtype=float)  # (4, 2) N/m
        self.B = np.array(params.damping_matrix(), dtype=float)    # (4, 2) N s/m
        self.kr = float(params.ground_rotation.stiffness)
        self.br = float(params.ground_rotation.damping)
        self.lengths = body.lengths[:3]
        self._A = _incidence()
        self._k, self._b = self.K.ravel(), self.B.ravel()
        self._KA = self._k[:, None] * self._A
        self._BA = self._b[:, None] * self._A
        self._kx, self._ky = self.K[1:, 0], self.K[1:, 1]
        self._bx, self._by = self.B[1:, 0], self.B[1:, 1]

    def _state(self, q, v):
        th, w = q[_ANGLES], v[_ANGLES]
        sx, sy = self.lengths * np.cos(th), self.lengths * np.sin(th)
        delta = self._A @ q
        delta[_ROWS_X] += sx
        delta[_ROWS_Y] += sy
        rate = self._A @ v
        rate[_ROWS_X] -= w * sy
        rate[_ROWS_Y] += w * sx
        return sx, sy, w, delta, self._k * delta + self._b * rate

    def _generalized(self, q, v, sx, sy, F) -> np.ndarray:
        G = -self._A.T @ F  # +F on the upper link's origin, −F on the lower link's point
        G[_ANGLES] -= sx * F[_ROWS_Y] - sy * F[_ROWS_X]
        G[2] -= self.kr * q[2] + self.br * v[2]
        return G

    def forces(self, q, v) -> tuple[np.ndarray, np.ndarray]:
        """(F, δ): force of the lower link on the upper one (N) and deformation (m), 4×2 each,
        rows GTC, TC1, TC2, TC3."""
        _, _, _, delta, F = self._state(q, v)
        return F.reshape(4, 2), delta.reshape(4, 2)

    def ground_moment(self, q, v, force0) -> float:
        """Moment of the ground on the foot about the world origin (GTC), N m (z)."""
        x0 = q[:2]
        return float(-self.kr * q[2] - self.br * v[2] + x0[0] * force0[1] - x0[1] * force0[0])

    def generalized(self, q, v) -> np.ndarray:
        """Generalized force of the couplings and the restraint on the 12 coordinates."""
        sx, sy, _, _, F = self._state(q, v)
        return self._generalized(q, v, sx, sy, F)

    def partials(self, q, v) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(generalized force 12, ∂/∂q 12×12, ∂/∂v 12×12)."""
        sx, sy, w, _, F = self._state(q, v)
        G = self._generalized(q, v, sx, sy, F)
        dFq, dFv = self._KA.copy(), self._BA.copy()
        dFq[_ROWS_X, _ANGLES] -= self._kx * sy + self._bx * w * sx
        dFq[_ROWS_Y, _ANGLES] += self._ky * sx - self._by * w * sy
        dFv[_ROWS_X, _ANGLES] -= self._bx * sy
        dFv[_ROWS_Y, _ANGLES] += self._by * sx
        out = []
        for dF in (dFq, dFv):
            dG = -self._A.T @ dF
            dG[_ANGLES] -= sx[:, None] * dF[_ROWS_Y] - sy[:, None] * dF[_ROWS_X]
            out.append(dG)
        dGq, dGv = out
        dGq[_ANGLES, _ANGLES] += sx * F[_ROWS_X] + sy * F[_ROWS_Y]
        dGq[2, 2] -= self.kr
        dGv[2, 2] -= self.br
        return G, dGq, dGv
