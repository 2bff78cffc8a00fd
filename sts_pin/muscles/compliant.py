"""Nine De Groote 2016 musculotendons with compliant tendons (``model_a.muscles.tendon = compliant``).

State per muscle: activation a and the normalised tendon force f̃_T (De Groote 2016's explicit
formulation). From f̃_T the tendon curve gives the tendon length l_T = l_s·l̃_T(f̃_T), the fibre
takes the rest, w = L(θ) − l_T, l_M = √(h² + w²), cos α = w/l_M, and the fibre velocity ṽ
(normalised by v_max l_opt) follows from the force balance along the tendon

    f̃_T / cos α = a f_L(l̃_M) f_V(ṽ) + s_PE f_PE(l̃_M) + β_d ṽ,

strictly increasing in ṽ because β_d > 0 (solved by Newton from the damping-free inverse). Then

    df̃_T/dt = f_T'(l̃_T) (dL/dt − v_M / cos α) / l_s,   v_M = ṽ v_max l_opt,  dL/dt = −R(θ)·ω,

and the joint torque is R(θ)ᵀ F_max f̃_T. The excitation rule takes each muscle's isometric
capacity at its current fibre length (F_max cos α f_L f_V(0)); the partials of the balance come
from the implicit function theorem.
"""
from __future__ import annotations

import math

import numpy as np

from ..components import Partials
from ..params import HillMuscleParameters
from . import curves
from .hill import LN_MAX, LN_MIN, HillMuscles, _DEMAND, _Q, _V

NEWTON_STEPS = 6


class CompliantHillMuscles(HillMuscles):
    """Component: states activation[m], tendon_force[m]; inputs τ_d, θ_A, ω_A."""

    def __init__(self, params: HillMuscleParameters):
        super().__init__(params)
        self.state_labels = tuple(f"activation[{m}]" for m in self.names) + \
            tuple(f"tendon_force[{m}]" for m in self.names)
        self.k_t = math.log((1.0 + curves.C3) / curves.C1) / params.tendon_strain_at_one_norm_force
        self.fv0 = float(curves.force_velocity(np.zeros(1))[0][0])
        n = self.n
        self._a, self._f = slice(0, n), slice(n, 2 * n)

    # -- fibre from the tendon force ---------------------------------------------------------------
    def fibre(self, q, a, ft, derivative: bool = False):
        L, R = self.geometry.length_and_moment_arms(q)
        shifted = np.maximum(ft + curves.C3, 1e-6)          # keeps wild trial states finite
        lt = self.slack * (curves.C2 + np.log(shifted / curves.C1) / self.k_t)
        w = L - lt
        lm = np.sqrt(self._h2 + w * w)
        cos = w / lm
        raw = lm / self.lopt
        ln = np.minimum(np.maximum(raw, LN_MIN), LN_MAX)
        fl, dfl = curves.active_force_length(ln, True)
        fpe, dfpe = curves.passive_force_length(ln, True)
        beta, s = self.params.fiber_damping, self.passive_scale
        target = ft / cos - s * fpe
        act = a * fl
        guess = np.minimum(np.maximum(target / np.maximum(act, 1e-6), 0.01), 1.75)
        v = (np.sinh((guess - curves.D4) / curves.D1) - curves.D3) / curves.D2
        for _ in range(NEWTON_STEPS):
            fv, dfv = curves.force_velocity(v)
            v = v - (act * fv + beta * v - target) / (act * dfv + beta)
        fv, dfv = curves.force_velocity(v)
        out = dict(L=L, R=R, lt=lt, w=w, lm=lm, cos=cos, ln=ln, fl=fl, fpe=fpe, vn=v, fv=fv,
                   shifted=shifted)
        if derivative:
            inside = (raw > LN_MIN) & (raw < LN_MAX)
            out.update(dfl=dfl * inside, dfpe=dfpe * inside, dfv=dfv)
        return out

    def capacity(self, m):
        """(isometric active capacity, passive force) along each tendon, N."""
        k = self.fmax * m["cos"]
        return k * m["fl"] * self.fv0, k * self.passive_scale * m["fpe"]

    # -- component interface -------------------------------------------------------------------------
    def evaluate(self, t, x, u):
        a, ft = x[self._a], x[self._f]
        m = self.fibre(u[_Q], a, ft)
        R = m["R"]
        A, P = self.capacity(m)
        G, b = R.T * A, u[_DEMAND] - R.T @ P
        e = self.rule.solve(G, b)[0]
        vmt = -(R @ u[_V])
        dft = self.k_t * m["shifted"] / self.slack * (vmt - self.vscale * m["vn"] / m["cos"])
        rate = curves.activation_rate_value(e, a, *self._act)
        tau = R.T @ (self.fmax * ft)
        if self.reserves:
            tau = tau + (b - G @ e)
        return np.concatenate([rate, dft]), {"muscles.torque": tau}

    def output_signals(self, t, x, u):
        if self.reserves:   # the reserve needs the rule at this state
            return self.evaluate(t, x, u)[1]
        L, R = self.geometry.length_and_moment_arms(u[_Q])
        return {"muscles.torque": R.T @ (self.fmax * x[self._f])}

    def partials(self, t, x, u) -> Partials:
        a, ft = x[self._a], x[self._f]
        q, omega, demand = u[_Q], u[_V], u[_DEMAND]
        n = self.n
        m = self.fibre(q, a, ft, derivative=True)
        R, cos, lm, v, fl, fv = m["R"], m["cos"], m["lm"], m["vn"], m["fl"], m["fv"]
        dR = self.geometry.moment_arm_derivatives(q)                  # n × 3(j) × 3(k)
        sin2 = 1.0 - cos * cos
        beta, s = self.params.fiber_damping, self.passive_scale
        dln_dw = cos / self.lopt
        dcos_dw = sin2 / lm
        dw_dft = -self.slack / (self.k_t * m["shifted"])
        dw_dq = -R                                                     # n × 3
        # force balance g(ṽ; a, w, f̃_T) = a f_L f_V + β ṽ − (f̃_T/cos − s f_PE) = 0
        g_v = a * fl * m["dfv"] + beta
        g_a = fl * fv
        dT_dw = -ft / (cos * cos) * dcos_dw - s * m["dfpe"] * dln_dw
        g_w = a * m["dfl"] * dln_dw * fv - dT_dw
        v_a = -g_a / g_v
        v_w = -g_w / g_v
        v_ft = v_w * dw_dft + (1.0 / cos) / g_v
        # df̃_T/dt = c (dL/dt − V ṽ / cos), c = k_T (f̃_T + c3)/l_s
        c = self.k_t * m["shifted"] / self.slack
        vmt = -(R @ omega)
        D = vmt - self.vscale * v / cos
        D_v = -self.vscale / cos
        D_w = self.vscale * v * dcos_dw / (cos * cos)
        dft_dft = self.k_t / self.slack * D + c * (D_v * v_ft + D_w * dw_dft)
        dft_da = c * D_v * v_a
        dvmt_dq = -np.einsum("ijk,j->ik", dR, omega)
        dft_dq = c[:, None] * (dvmt_dq + (D_v * v_w + D_w)[:, None] * dw_dq)
        dft_dw = -c[:, None] * R
        # excitation rule: G = Rᵀ diag(A), b = τ_d − Rᵀ P, A and P functions of w
        A, P = self.capacity(m)
        dA_dw = self.fmax * (dcos_dw * fl + cos * m["dfl"] * dln_dw) * self.fv0
        dP_dw = self.fmax * s * (dcos_dw * m["fpe"] + cos * m["dfpe"] * dln_dw)
        G, b = R.T * A, demand - R.T @ P
        e, free, upper, lam = self.rule.solve(G, b)
        dRk = np.transpose(dR, (2, 0, 1))                              # 3(k) × n × 3(j)
        dG = np.zeros((3 + n, 3, n))
        db = np.zeros((3 + n, 3))
        dG[:3] = np.einsum("kij,i->kji", dRk, A) + np.einsum("ij,ik->kji", R, dA_dw[:, None] * dw_dq)
        db[:3] = -(np.einsum("kij,i->kj", dRk, P) + np.einsum("ij,ik->kj", R, dP_dw[:, None] * dw_dq))
        idx = np.arange(n)
        dG[3 + idx, :, idx] = R * (dA_dw * dw_dft)[:, None]
        db[3:] = -R * (dP_dw * dw_dft)[:, None]
        de, de_dd = self.rule.partials(G, b, e, free, upper, lam, dG, db)   # n × (3 + n), n × 3
        _, ra_e, ra_a = curves.activation_rate(e, a, *self._act)
        jac = np.zeros((2 * n, 2 * n))
        jac[self._a, self._a] = np.diag(ra_a)
        jac[self._a, self._f] = ra_e[:, None] * de[:, 3:]
        jac[self._f, self._a] = np.diag(dft_da)
        jac[self._f, self._f] = np.diag(dft_dft)
        top = lambda d: np.vstack([ra_e[:, None] * d, np.zeros((n, 3))])
        F = self.fmax * ft
        dtau_dq = np.einsum("kij,i->jk", dRk, F)
        dy_dx = np.hstack([np.zeros((3, n)), R.T * self.fmax])
        dy_du = {_Q: dtau_dq}
        if self.reserves:   # directions of dG, db, de: θ (3), then f̃_T (n)
            dres, dres_dd = self.reserve_partials(G, e, dG, db, de, de_dd)
            dy_dx = dy_dx + np.hstack([np.zeros((3, n)), dres[:, 3:]])
            dy_du = {_Q: dtau_dq + dres[:, :3], _DEMAND: dres_dd}
        return Partials(
            dx_dx=jac,
            dx_du={_DEMAND: top(de_dd), _Q: top(de[:, :3]) + np.vstack([np.zeros((n, 3)), dft_dq]),
                   _V: np.vstack([np.zeros((n, 3)), dft_dw])},
            dy_dx={"muscles.torque": dy_dx},
            dy_du={"muscles.torque": dy_du})

    # -- start and records -------------------------------------------------------------------------
    def initial_state(self, q, v, demand) -> np.ndarray:
        """Rest: activations from the rule and tendon forces in balance with them (ṽ = 0)."""
        self.check_posture(q)
        ft = np.zeros(self.n)
        a = np.zeros(self.n)
        for _ in range(200):
            m = self.fibre(q, a, ft)
            A, P = self.capacity(m)
            a = self.rule.solve(m["R"].T * A, demand - m["R"].T @ P)[0].copy()
            new = (A * a + P) / self.fmax            # balance at ṽ = 0: f̃_T = cos(a f_L f_V(0) + s f_PE)
            if np.abs(new - ft).max() < 1e-13:
                ft = new
                break
            ft = new
        return np.concatenate([a, ft])

    def record(self, x, q, v, demand) -> dict[str, np.ndarray]:
        a, ft = x[self._a], x[self._f]
        m = self.fibre(q, a, ft)
        R = m["R"]
        A, P = self.capacity(m)
        G, b = R.T * A, demand - R.T @ P
        e = self.rule.solve(G, b)[0]
        short = b - G @ e
        F = self.fmax * ft
        k = self.fmax * m["cos"]
        beta = self.params.fiber_damping
        capacity = k * (m["fl"] * m["fv"] + self.passive_scale * m["fpe"] + beta * m["vn"])
        return {"excitation": e, "activation": a, "fibre_length": m["lm"],
                "fibre_velocity": m["vn"] * self.vscale, "force": F, "torque": R.T @ F,
                "shortfall": short, "reserve": short if self.reserves else np.zeros(3),
                "capacity": capacity, "normalised_fibre_length": m["ln"],
                "tendon_length": m["lt"]}
