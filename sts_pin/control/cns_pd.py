"""The CNS's COM PD controller of model-V (eq 44-45).

T_d = C_P ε + R_D ε̇ with ε = COMB − COM-V (the force pulls toward COMB; eq 45 writes the
opposite sign, DESIGN.md §3). It acts at each link's COM in proportion to its mass (eq 44), which
is exactly the generalized force J_comᵀ T_d.
"""
from __future__ import annotations

import numpy as np

from ..params import ModelVParameters


class ComPD:
    def __init__(self, params: ModelVParameters):
        self.stiffness = params.com_stiffness
        self.damping = params.com_damping

    def force(self, comb: np.ndarray, comb_vel: np.ndarray, com: np.ndarray, com_vel: np.ndarray) -> np.ndarray:
        """T_d (x, y), N."""
        return self.stiffness * (comb - com) + self.damping * (comb_vel - com_vel)

    def force_values(self, comb, comb_vel, cx: float, cy: float, vx: float, vy: float) -> tuple[float, float]:
        """:meth:`force` in floats (the rhs's path): COMB and its velocity as (x, y) pairs."""
        kp, kd = self.stiffness, self.damping
        return (kp * (comb[0] - cx) + kd * (comb_vel[0] - vx),
                kp * (comb[1] - cy) + kd * (comb_vel[1] - vy))

    def static_sag(self, weight: float) -> float:
        """Distance COM-V sits below COMB when the PD alone carries ``weight`` (N), m."""
        return weight / self.stiffness
