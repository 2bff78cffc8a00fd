"""Per-joint PID of model-A (eq 26-28, 32; Table 6).

τ_CR = K_P (θ_V − θ_A) + K_D (ω_V − ω_A) + K_I z with ż = θ_V − θ_A. The D term acts on the rate
error (eq 27 writes ε where ε̇ is meant; DESIGN.md §3). The PID reads model-V's angles as
signals: nothing acts back on model-V.
"""
from __future__ import annotations

import numpy as np

from ..params import JOINTS, PIDGains


class JointPID:
    name = "model_a.pid"
    state_labels = tuple(f"integral[{j}]" for j in JOINTS)
    """∫(θ_V − θ_A) dt per joint, rad s."""

    def __init__(self, gains: PIDGains):
        self.kp = np.array(gains.kp, dtype=float)
        self.kd = np.array(gains.kd, dtype=float)
        self.ki = np.array(gains.ki, dtype=float)

    def output(self, integral, theta_v, omega_v, theta_a, omega_a) -> np.ndarray:
        """τ_CR (eq 32), N m."""
        return self.kp * (theta_v - theta_a) + self.kd * (omega_v - omega_a) + self.ki * integral

    def derivative(self, theta_v, theta_a) -> np.ndarray:
        return theta_v - theta_a

    def integral_for(self, torque: np.ndarray) -> np.ndarray:
        """The integral state that gives ``torque`` with zero errors (static preset at t0)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.where(self.ki > 0, torque / self.ki, 0.0)
        return z
