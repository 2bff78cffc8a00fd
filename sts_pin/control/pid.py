"""Per-joint PID of model-A (eq 26-28, 32; Table 6).

τ_CR = K_P (θ_V − θ_A) + K_D (ω_V − ω_A) + K_I z with ż = θ_V − θ_A. The D term acts on the rate
error (eq 27 writes ε where ε̇ is meant; DESIGN.md §3). The PID reads model-V's angles as
signals: nothing acts back on model-V.
"""
from __future__ import annotations

import numpy as np

from ..components import Partials
from ..params import JOINTS, PIDGains


class JointPID:
    """Component: inputs θ_V, ω_V (model-V) and θ_A, ω_A (model-A); output τ_CR."""

    name = "model_a.pid"
    state_labels = tuple(f"integral[{j}]" for j in JOINTS)
    """∫(θ_V − θ_A) dt per joint, rad s."""
    inputs = ("model_v.q", "model_v.v", "model_a.q", "model_a.v")
    outputs = ("model_a.pid.torque",)
    state_outputs: dict = {}

    def __init__(self, gains: PIDGains):
        self.kp = np.array(gains.kp, dtype=float)
        self.kd = np.array(gains.kd, dtype=float)
        self.ki = np.array(gains.ki, dtype=float)
        self._kp, self._kd, self._ki = self.kp.tolist(), self.kd.tolist(), self.ki.tolist()
        eye = np.eye(3)
        self._partials = Partials(
            dx_du={"model_v.q": eye, "model_a.q": -eye},
            dy_dx={"model_a.pid.torque": np.diag(self.ki)},
            dy_du={"model_a.pid.torque": {"model_v.q": np.diag(self.kp), "model_v.v": np.diag(self.kd),
                                          "model_a.q": -np.diag(self.kp), "model_a.v": -np.diag(self.kd)}})

    def evaluate(self, t, z, u):
        error, tau = self._values(z, u)
        return np.array(error), {"model_a.pid.torque": np.array(tau)}

    def output_signals(self, t, z, u):
        return {"model_a.pid.torque": np.array(self._values(z, u)[1])}

    def output_series(self, t, Z, U):
        """τ_CR over time: ``Z`` the integrals (3 × n), ``U`` the angle and rate signals (3 × n
        each); the same operations as :meth:`_values`, per joint and time."""
        error = U["model_v.q"] - U["model_a.q"]
        return {"model_a.pid.torque": self.kp[:, None] * error
                + self.kd[:, None] * (U["model_v.v"] - U["model_a.v"]) + self.ki[:, None] * Z}

    def _values(self, z, u) -> tuple[list[float], list[float]]:
        """(θ_V − θ_A, τ_CR) per joint in floats: numpy costs ~1 µs per call on three elements."""
        error = [a - b for a, b in zip(u["model_v.q"].tolist(), u["model_a.q"].tolist())]
        tau = [kp * e + kd * (a - b) + ki * zi for kp, kd, ki, e, a, b, zi in
               zip(self._kp, self._kd, self._ki, error, u["model_v.v"].tolist(), u["model_a.v"].tolist(),
                   z.tolist())]
        return error, tau

    def partials(self, t, z, u) -> Partials:
        """Constant: ∂ż/∂(θ_V, θ_A) = (I, −I); ∂τ_CR/∂(z, θ_V, ω_V, θ_A, ω_A) = (K_I, K_P, K_D, −K_P, −K_D)."""
        return self._partials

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


class JointPIDRate:
    """Component: the rate of the PID's torque, dτ_CR/dt = K_P (ω_V − ω_A) + K_D (α_V − α_A)
    + K_I (θ_V − θ_A) (eq 32 differentiated), N m/s, from both bodies' accelerations; no state.
    Read by the anticipating excitation rule (:mod:`sts_pin.muscles.anticipation`)."""

    name = "model_a.pid.rate"
    state_labels = ()
    state_outputs: dict = {}
    inputs = ("model_v.q", "model_v.v", "model_v.acceleration",
              "model_a.q", "model_a.v", "model_a.acceleration")
    outputs = ("model_a.pid.torque_rate",)

    def __init__(self, pid: JointPID):
        self.kp, self.kd, self.ki = pid.kp, pid.kd, pid.ki
        self._kp, self._kd, self._ki = pid._kp, pid._kd, pid._ki
        kp, kd, ki = np.diag(self.kp), np.diag(self.kd), np.diag(self.ki)
        self._empty = np.empty(0)
        self._partials = Partials(dy_du={"model_a.pid.torque_rate": {
            "model_v.q": ki, "model_v.v": kp, "model_v.acceleration": kd,
            "model_a.q": -ki, "model_a.v": -kp, "model_a.acceleration": -kd}})

    def output_signals(self, t, x, u):
        # per joint in floats, as JointPID._values (numpy costs ~1 µs per call on three elements)
        rate = [kp * (wv - wa) + kd * (av - aa) + ki * (qv - qa) for kp, kd, ki, wv, wa, av, aa, qv, qa in
                zip(self._kp, self._kd, self._ki, u["model_v.v"].tolist(), u["model_a.v"].tolist(),
                    u["model_v.acceleration"].tolist(), u["model_a.acceleration"].tolist(),
                    u["model_v.q"].tolist(), u["model_a.q"].tolist())]
        return {"model_a.pid.torque_rate": np.array(rate)}

    def evaluate(self, t, x, u):
        return self._empty, self.output_signals(t, x, u)

    def partials(self, t, x, u) -> Partials:
        """Constant: the gains (K_I, K_P, K_D, −K_I, −K_P, −K_D)."""
        return self._partials
