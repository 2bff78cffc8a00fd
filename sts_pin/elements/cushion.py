"""Nonlinear cushion of the conditional rotational coupling at the joint limits (eq 17-20).

Outside ``[min, max]`` the deformation is θ_d = θ − θ_max (or θ − θ_min) and, with
r = |θ_d| / θ_d,max and f(r) = r² / (1 − r²),

    τ = −C2 f(r) sign(θ_d) − R2 f(r) ω    while moving into the limit (θ_d ω ≥ 0),
    τ = −C2 f(r) sign(θ_d)               while the cushion recovers (θ_d ω < 0),

eq 17-20 (Table 4: C2 = 5 N m, R2 = 20 N m s/rad). f goes to infinity at r = 1; past
``tangent_from`` (0.95) it is continued by its tangent so the torque and its Jacobian stay finite
and C¹, and the solve is stopped by a terminal event at r = 1 (DESIGN.md §3).
"""
from __future__ import annotations

import numpy as np

from ..params import CushionParameters, JointLimits


class DeformationLimitError(RuntimeError):
    """A cushion reached its maximum permissible deformation (Table 5)."""


class Cushion:
    """The C2/R2 cushions of the three joints of one model, vectorised over (ankle, knee, hip)."""

    def __init__(self, limits: JointLimits, params: CushionParameters):
        self.lower = np.radians(limits.min_deg)
        self.upper = np.radians(limits.max_deg)
        self.max_deformation = np.radians(limits.max_deformation_deg)
        self.stiffness = params.stiffness
        self.damping = params.damping
        r0 = params.tangent_from
        self._r0 = r0
        self._f0 = r0 * r0 / (1.0 - r0 * r0)
        self._df0 = 2.0 * r0 / (1.0 - r0 * r0) ** 2
        self._lower, self._upper = self.lower.tolist(), self.upper.tolist()
        self._max_deformation = self.max_deformation.tolist()

    def kernel_parameters(self) -> np.ndarray:
        """(lower[3], upper[3], max_deformation[3] in rad, C2 in N m, R2 in N m s/rad, r0,
        f(r0), f'(r0)): the layout of :func:`sts_pin.kernels.chain.cushion`."""
        return np.array([*self._lower, *self._upper, *self._max_deformation, self.stiffness,
                         self.damping, self._r0, self._f0, self._df0])

    def deformation(self, theta: np.ndarray) -> np.ndarray:
        """Signed deformation θ_d beyond the limits (0 inside), rad."""
        # minimum/maximum rather than np.clip: the same numbers at half the cost on 3 elements
        return theta - np.minimum(np.maximum(theta, self.lower), self.upper)

    def fraction(self, theta: np.ndarray) -> np.ndarray:
        """|θ_d| as a fraction of the maximum permissible deformation."""
        return np.abs(self.deformation(theta)) / self.max_deformation

    def largest_fraction(self, theta: np.ndarray) -> float:
        """``fraction(theta).max()`` of one posture (three angles), in floats: the solve's event
        function calls it at every step."""
        fractions = [abs(d) / m for d, m in zip(self._deformations(theta.tolist()), self._max_deformation)]
        if not all(f == f for f in fractions):
            return float("nan")  # as numpy's max
        return max(fractions)

    def _deformations(self, theta: list[float]) -> list[float]:
        """:meth:`deformation` of three floats (the same numbers: th − th is 0 inside the limits,
        and NaN for NaN, as numpy's)."""
        return [th - hi if th > hi else (th - lo if th < lo else th - th)
                for th, lo, hi in zip(theta, self._lower, self._upper)]

    def shape(self, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """f(r) = r²/(1 − r²) (eq 19-20) continued by its tangent past ``tangent_from``; and f'(r)."""
        inner = np.minimum(r, self._r0)
        f = inner * inner / (1.0 - inner * inner)
        df = 2.0 * inner / (1.0 - inner * inner) ** 2
        past = r > self._r0
        if past.any():
            f = np.where(past, self._f0 + self._df0 * (r - self._r0), f)
            df = np.where(past, self._df0, df)
        return f, df

    def torque(self, theta: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Cushion torque, N m (the right-hand side's path: no partials)."""
        return np.array(self.torque_values(np.asarray(theta, dtype=float).tolist(),
                                           np.asarray(omega, dtype=float).tolist()))

    def torque_values(self, theta: list[float], omega: list[float]) -> list[float]:
        """:meth:`torque` of three Python floats per argument, as a list: the rhs's path.

        numpy costs about 1 µs per call on three elements, several times this arithmetic, so
        the joints go one by one in floats: the same operations in the same order as
        :meth:`torque_and_partials` (so the same numbers, bit for bit)."""
        d = self._deformations(theta)
        if d[0] == 0.0 and d[1] == 0.0 and d[2] == 0.0:
            return [0.0, 0.0, 0.0]
        c2, r0, tau = self.stiffness, self._r0, []
        for di, w, dmax in zip(d, omega, self._max_deformation):
            r = abs(di) / dmax
            if r > r0:
                f = self._f0 + self._df0 * (r - r0)
            else:
                f = r * r / (1.0 - r * r)
            into = self.damping if di * w >= 0.0 else 0.0  # R2 acts only while moving into the limit
            sign = 1.0 if di > 0.0 else (-1.0 if di < 0.0 else di)
            tau.append(-c2 * f * sign - into * f * w)
        return tau

    def torque_series(self, theta: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """:meth:`torque` of many postures at once (n × 3 each, rad and rad/s), N m: the same
        operations as :meth:`torque_values`, per element."""
        d = self.deformation(theta)
        r = np.abs(d) / self.max_deformation
        r0 = self._r0
        with np.errstate(divide="ignore", invalid="ignore"):
            f = np.where(r > r0, self._f0 + self._df0 * (r - r0), r * r / (1.0 - r * r))
        into = np.where(d * omega >= 0.0, self.damping, 0.0)
        return -self.stiffness * f * np.sign(d) - into * f * omega

    def torque_and_partials(self, theta: np.ndarray, omega: np.ndarray):
        """Cushion torque (N m) and its diagonal partials ∂τ/∂θ (N m/rad), ∂τ/∂ω (N m s/rad)."""
        tau, dq, dv = [], [], []
        c2, r0 = self.stiffness, self._r0
        theta, omega = np.asarray(theta, dtype=float).tolist(), np.asarray(omega, dtype=float).tolist()
        for di, w, dmax in zip(self._deformations(theta), omega, self._max_deformation):
            sign = 1.0 if di > 0.0 else (-1.0 if di < 0.0 else di)  # np.sign
            r = abs(di) / dmax
            if r > r0:  # the tangent continuation (see shape)
                f, df = self._f0 + self._df0 * (r - r0), self._df0
            else:
                g = 1.0 - r * r
                f, df = r * r / g, 2.0 * r / (g * g)  # numpy's ** 2 of an array is g * g
            into = self.damping if di * w >= 0.0 else 0.0  # R2 acts only while moving into the limit
            tau.append(-c2 * f * sign - into * f * w)
            dq.append(-(c2 + into * w * sign) * df / dmax)
            dv.append(-into * f)
        return np.array(tau), np.array(dq), np.array(dv)
