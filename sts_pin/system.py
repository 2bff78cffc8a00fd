"""The interconnected system: state layout, right-hand side, analytic Jacobian.

One :class:`StateLayout` assigns every component its slice of the augmented state vector and
the labels ``component.local_label`` (e.g. ``model_a.pid.integral[knee]``); nothing else indexes
the global vector by number. Evaluation order (DESIGN.md §4): COMB source → model-V
(kinematics, PD, cushions, ABA) → PID (reads θ_V, ω_V, θ_A, ω_A) → model-A (cushions, seat, ABA).
Nothing flows back from model-A to model-V.
"""
from __future__ import annotations

import numpy as np

from .control.pid import JointPID
from .models import ModelA, ModelV
from .params import JOINTS


class StateLayout:
    """Offsets and labels of the components' states in one vector."""

    def __init__(self, components):
        self.slices: dict[str, slice] = {}
        self.labels: list[str] = []
        offset = 0
        for comp in components:
            if comp.name in self.slices:
                raise ValueError(f"duplicate component name {comp.name!r}")
            n = len(comp.state_labels)
            self.slices[comp.name] = slice(offset, offset + n)
            self.labels += [f"{comp.name}.{label}" for label in comp.state_labels]
            offset += n
        self.size = offset

    def index(self, label: str) -> int:
        return self.labels.index(label)

    def split(self, name: str, n_parts: int = 1):
        """The component's slice, or that slice cut into ``n_parts`` equal sub-slices."""
        s = self.slices[name]
        if n_parts == 1:
            return s
        n = (s.stop - s.start) // n_parts
        if n * n_parts != s.stop - s.start:
            raise ValueError(f"{name}: {s.stop - s.start} states do not split into {n_parts}")
        return [slice(s.start + i * n, s.start + (i + 1) * n) for i in range(n_parts)]

    def pack(self, parts: dict[str, np.ndarray]) -> np.ndarray:
        x = np.empty(self.size)
        for name, value in parts.items():
            s = self.slices[name]
            value = np.asarray(value, dtype=float)
            if value.shape != (s.stop - s.start,):
                raise ValueError(f"{name}: expected {s.stop - s.start} states, got {value.shape}")
            x[s] = value
        return x


class System:
    """Model-V, model-A and the PIDs, integrated together."""

    def __init__(self, model_v: ModelV, model_a: ModelA, pid: JointPID, trajectory):
        self.model_v, self.model_a, self.pid, self.trajectory = model_v, model_a, pid, trajectory
        self.layout = StateLayout([model_v, model_a, pid])
        self._vq, self._vv = self.layout.split(model_v.name, 2)
        self._aq, self._av = self.layout.split(model_a.name, 2)
        self._z = self.layout.split(pid.name)
        self.n_rhs = 0
        self.n_jac = 0

    def _unpack(self, x):
        return x[self._vq], x[self._vv], x[self._aq], x[self._av], x[self._z]

    def _comb(self, t):
        cx, cy, vx, vy = self.trajectory(t)
        return np.array([cx, cy]), np.array([vx, vy])

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        self.n_rhs += 1
        qv, vv, qa, va, z = self._unpack(x)
        comb, comb_vel = self._comb(t)
        av = self.model_v.acceleration(qv, vv, comb, comb_vel, t)
        tau_pid = self.pid.output(z, qv, vv, qa, va)
        aa = self.model_a.acceleration(qa, va, tau_pid)
        dx = np.empty(self.layout.size)
        dx[self._vq] = vv
        dx[self._vv] = av
        dx[self._aq] = va
        dx[self._av] = aa
        dx[self._z] = self.pid.derivative(qv, qa)
        return dx

    def jacobian(self, t: float, x: np.ndarray) -> np.ndarray:
        """∂(rhs)/∂x, from Pinocchio's ABA derivatives and each element's own partials."""
        self.n_jac += 1
        qv, vv, qa, va, z = self._unpack(x)
        comb, comb_vel = self._comb(t)
        pid = self.pid
        tau_pid = pid.output(z, qv, vv, qa, va)
        dv_dq, dv_dv = self.model_v.acceleration_partials(qv, vv, comb, comb_vel, t)
        da_dq, da_dv, minv = self.model_a.acceleration_partials(qa, va, tau_pid)
        vq, vv_, aq, av, zs = self._vq, self._vv, self._aq, self._av, self._z
        jac = np.zeros((self.layout.size, self.layout.size))
        eye = np.eye(vq.stop - vq.start)
        jac[vq, vv_] = eye
        jac[vv_, vq] = dv_dq
        jac[vv_, vv_] = dv_dv
        jac[aq, av] = eye
        # ∂τ_CR/∂(θ_V, ω_V, θ_A, ω_A, z) = (K_P, K_D, −K_P, −K_D, K_I)
        jac[av, vq] = minv * pid.kp
        jac[av, vv_] = minv * pid.kd
        jac[av, aq] = da_dq - minv * pid.kp
        jac[av, av] = da_dv - minv * pid.kd
        jac[av, zs] = minv * pid.ki
        jac[zs, vq] = eye
        jac[zs, aq] = -eye
        return jac

    def limit_margin(self, t: float, x: np.ndarray) -> float:
        """1 − the largest cushion deformation fraction of both models; 0 at a maximum deformation."""
        qv, _, qa, _, _ = self._unpack(x)
        return 1.0 - max(self.model_v.cushion.fraction(qv).max(), self.model_a.cushion.fraction(qa).max())

    def worst_cushion(self, x: np.ndarray) -> tuple[str, str, float]:
        """(model name, joint, fraction) of the most deformed cushion."""
        qv, _, qa, _, _ = self._unpack(x)
        fv, fa = self.model_v.cushion.fraction(qv), self.model_a.cushion.fraction(qa)
        if fv.max() >= fa.max():
            return self.model_v.name, JOINTS[int(fv.argmax())], float(fv.max())
        return self.model_a.name, JOINTS[int(fa.argmax())], float(fa.max())

    def unpack(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """Named parts of a state (or of a time series of states, columns = time)."""
        return {"q_v": x[self._vq], "v_v": x[self._vv], "q_a": x[self._aq],
                "v_a": x[self._av], "integral": x[self._z]}
