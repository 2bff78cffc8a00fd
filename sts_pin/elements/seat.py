"""Unilateral compliant seat under the hip joint centre (DESIGN.md §3; the thesis has no seat).

Vertical and frictionless: with δ = h_seat − y_hip the compression,
F = max(0, k δ − c ẏ_hip) while δ > 0, else 0. The damper never pulls.
"""
from __future__ import annotations

from ..params import SeatParameters


class Seat:
    def __init__(self, params: SeatParameters, height: float):
        self.stiffness = params.stiffness
        self.damping = params.damping
        self.height = height
        """Height of the undeformed seat surface, m."""

    def force(self, y: float, vy: float) -> tuple[float, float, float]:
        """Vertical force on the body (N) and its partials ∂F/∂y (N/m), ∂F/∂ẏ (N s/m)."""
        compression = self.height - y
        if compression <= 0.0:
            return 0.0, 0.0, 0.0
        f = self.stiffness * compression - self.damping * vy
        if f <= 0.0:
            return 0.0, 0.0, 0.0
        return f, -self.stiffness, -self.damping
