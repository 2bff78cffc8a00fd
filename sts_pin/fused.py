"""The rigid chain's rhs in one pass: what :meth:`System.rhs <sts_pin.system.System.rhs>`
computes component by component, fused, its arithmetic compiled (:mod:`sts_pin.kernels.chain`).

Why (issue 11: the rhs within 3× the cost of its own Pinocchio calls; measured in
``benchmarks/bench_rhs_floor.py``): Pinocchio's two ABAs and two or three COM Jacobians cost
4-6 µs per call, the component rhs around them 8.4× that. Written out in Python floats with no
components it is still 4-6×, unrolled by hand 2.9-3.1×: the rest is Python arithmetic between
the calls, and numba cannot call Pinocchio. Here each stretch of arithmetic between two
Pinocchio calls is one compiled kernel, so a call is Pinocchio's work plus a handful of
dispatches: 2.6× in the benchmark. The price is numba's import and the kernels' loading, about
0.45 s per process.

It covers the structures most runs have, and :func:`fuse` returns None for any other (the system
then uses its components): rigid joints; any COMB; the seat and the seat plan on or off; no
assistive device; muscles ``none`` or ``hill`` with the rigid tendon and the anticipating rule
(the default ``lookahead``). The muscles' own kernels are the components' methods, fallbacks
included. The components stay the definition: the outputs and every other structure use them,
the Jacobian is their partials (chained here by the chain rule written out for the two
structures: the generic chaining's numpy products, a few µs each, were 40-130 µs of it), and
``tests/test_fused.py`` holds this rhs, its signals and its Jacobian to the components'.
``solver.fused_rhs = false`` turns it off.
"""
from __future__ import annotations

import numpy as np

from .components import BodyComponent, ComSource
from .control.pid import JointPID, JointPIDRate
from .kernels import chain
from .models import ModelA, ModelV

_EVALUATION = ("comb", "model_v", "model_a.pid", "model_a")
_EVALUATION_MUSCLES = ("comb", "model_v", "model_a.pid", "muscles.joint_torque", "model_a",
                       "model_a.pid.rate", "muscles")
_LAYOUT = {"model_v": (0, 6), "model_a": (6, 12), "model_a.pid": (12, 15)}
_EMPTY = np.empty(0)
_ZERO_J = np.zeros((3, 3))
_ZERO_P = np.zeros(3)
_NO_PLAN = (0.0, 0.0, 0.0, 0.0, 0.0)


def _covered(system) -> bool:
    names = tuple(c.name for c in system.components)
    if names not in (_EVALUATION, _EVALUATION_MUSCLES):
        return False
    if type(system["comb"]) is not ComSource or type(system["model_a.pid"]) is not JointPID:
        return False
    for name, kind in (("model_v", ModelV), ("model_a", ModelA)):
        comp = system[name]
        if type(comp) is not BodyComponent or type(comp.model) is not kind:
            return False
    if names == _EVALUATION_MUSCLES:
        from .muscles.anticipation import AnticipatingHillMuscles, MuscleTorque
        muscles = system["muscles"]
        if (type(muscles) is not AnticipatingHillMuscles or type(system["muscles.joint_torque"]) is not MuscleTorque
                or type(system["model_a.pid.rate"]) is not JointPIDRate):
            return False
        if system.layout.slices["muscles"] != slice(15, 15 + muscles.n):
            return False
    return all(system.layout.slices[name] == slice(*span) for name, span in _LAYOUT.items())


def fuse(system) -> "FusedRhs | None":
    """The fused rhs of ``system``, or None when its structure is not one this module covers."""
    return FusedRhs(system) if _covered(system) else None


class FusedRhs:
    """``rhs(t, x)`` of a covered system, and the signals of its last call (for the Jacobian)."""

    def __init__(self, system):
        mv, ma = system["model_v"].model, system["model_a"].model
        bv, ba = mv.body, ma.body
        pid = system["model_a.pid"]
        self._trajectory = system["comb"].trajectory
        # the bodies' Pinocchio calls (body.py is the one module that calls Pinocchio)
        self._v = (bv.com_jacobian_raw, bv.com_view, bv.aba)
        self._a = ba.aba
        self._v_param = np.array([bv._moving_share, *bv._foot_term, mv.pd.stiffness, mv.pd.damping,
                                  *mv._learned_damping])
        self._v_cushion, self._a_cushion = mv.cushion.kernel_parameters(), ma.cushion.kernel_parameters()
        self._gains = np.array([*pid._kp, *pid._kd, *pid._ki])
        self._damping = np.array(ma._damping)
        plan = self._plan = mv.seat_plan
        self._t_plan = plan.t_end if plan is not None else -np.inf
        self._hip_v = (bv.hip_jacobian_raw, bv.hip_view)
        seat = ma.seat
        self._hip_a = (ba.hip_jacobian_raw, ba.hip_view) if seat is not None else None
        self._seat = (1.0, seat.height, seat.stiffness, seat.damping) if seat is not None else (0.0,) * 4
        self.muscles = system["muscles"] if system.has("muscles") else None
        self._n_act = self.muscles.n if self.muscles is not None else 0
        self.rhs = self._rhs if self.muscles is None else self._rhs_muscles
        self._last = None
        # the kernels write into these (read by signals() only at the last call's point)
        self._tau_v, self._demand, self._tau_a = np.empty(3), np.empty(3), np.empty(3)
        self._prepare_jacobian(system)

    def _model_v(self, t, x):
        """(COMB, model-V's acceleration)."""
        com_jacobian, com, aba = self._v
        q = x[0:3]
        comb = self._trajectory(t)
        J = com_jacobian(q)
        if t < self._t_plan:
            hip_jacobian, hip = self._hip_v
            hip_J = hip_jacobian(q)
            plan = self._plan
            y_p, v_p, gain = plan.target(t)
            terms = (y_p, v_p, gain, plan.stiffness, plan.damping)
        else:
            hip_J, hip, terms = _ZERO_J, _ZERO_P, _NO_PLAN
        tau = self._tau_v
        chain.model_v_torque(x, J, com, comb, hip_J, hip, terms, self._v_param, self._v_cushion, tau)
        return comb, aba(q, x[3:6], tau)

    def _model_a(self, x, drive):
        """Model-A's acceleration under the drive torque ``drive``."""
        q = x[6:9]
        if self._hip_a is not None:
            hip_jacobian, hip = self._hip_a
            hip_J = hip_jacobian(q)
        else:
            hip_J, hip = _ZERO_J, _ZERO_P
        tau = self._tau_a
        chain.model_a_torque(x, drive, self._damping, self._a_cushion, hip_J, hip, self._seat, tau)
        return self._a(q, x[9:12], tau)

    def _rhs(self, t, x):
        comb, acc_v = self._model_v(t, x)
        demand = self._demand
        chain.pid_torque(x, self._gains, demand)
        acc_a = self._model_a(x, demand)
        self._last = (comb, acc_v, demand, acc_a)
        return chain.pack(x, acc_v, acc_a, _EMPTY)

    def _rhs_muscles(self, t, x):
        comb, acc_v = self._model_v(t, x)
        demand = self._demand
        chain.pid_torque(x, self._gains, demand)
        mus = self.muscles
        a = x[15:15 + self._n_act]
        torque, G, b, _ = mus.joint_torque_at(x[6:9], x[9:12], a, demand)
        acc_a = self._model_a(x, torque)
        rate = chain.pid_rate(x, acc_v, acc_a, self._gains)
        self._last = (comb, acc_v, demand, acc_a, torque, G, b, rate)
        return chain.pack(x, acc_v, acc_a, mus.activation_rate_at(G, b, rate, a))

    # ---- the Jacobian -------------------------------------------------------------------
    def _prepare_jacobian(self, system) -> None:
        """The constant parts of the chain rule, from the constant components' own partials:
        the PID's rows (ż = θ_V − θ_A), dτ_d/dx, and the state part of dτ_d/dt."""
        n = system.layout.size
        cols = system._state_signals
        self._n, self._cols = n, cols
        pid = system["model_a.pid"].partials(0.0, None, None)
        self._jac0 = np.zeros((n, n))
        rows = self._jac0[system.layout.slices["model_a.pid"]]
        for name, d in pid.dx_du.items():
            rows[:, cols[name]] += d
        self._demand_dx = np.zeros((3, n))
        self._demand_dx[:, system.layout.slices["model_a.pid"]] += pid.dy_dx["model_a.pid.torque"]
        self._place(self._demand_dx, pid.dy_du["model_a.pid.torque"])
        self._body_v, self._body_a = system["model_v"], system["model_a"]
        if self.muscles is None:
            return
        self._stage = system["muscles.joint_torque"]
        rate = system["model_a.pid.rate"].partials(0.0, None, None).dy_du["model_a.pid.torque_rate"]
        self._rate_dx = np.zeros((3, n))
        self._place(self._rate_dx, {k: d for k, d in rate.items() if k in cols})
        self._rate_acc = rate["model_v.acceleration"], rate["model_a.acceleration"]

    def _place(self, target, blocks: dict) -> None:
        for name, d in blocks.items():
            if name == "model_a.pid.torque":
                target += d @ self._demand_dx
            else:
                target[:, self._cols[name]] += d

    def jacobian(self, t, x, sig) -> np.ndarray:
        """∂(rhs)/∂x: the components' own partials chained as :meth:`System.jacobian
        <sts_pin.system.System.jacobian>` chains them, written out for the covered structures
        (about a fifth of the generic chaining's cost; tests hold the two equal)."""
        jac = self._jac0.copy()
        pv = self._body_v.partials(t, x[0:6], sig)
        jac[0:6, 0:6] = pv.dx_dx
        pa = self._body_a.partials(t, x[6:12], sig)
        drive = pa.dx_du[self._body_a.torque_input]                 # ∂(q̇, v̇)_A/∂τ, 6 × 3
        jac[6:12, 6:12] += pa.dx_dx
        if self.muscles is None:
            jac[6:12] += drive @ self._demand_dx
            return jac
        stage = self._stage.partials(t, _EMPTY, sig).dy_du
        torque_dx = np.zeros((3, self._n))
        self._place(torque_dx, stage["muscles.torque"])
        jac[6:12] += drive @ torque_dx
        # dτ_d/dt reads both accelerations, whose du/dx are the bodies' v̇ rows just assembled
        to_v, to_a = self._rate_acc
        rate_dx = self._rate_dx + to_v @ jac[3:6] + to_a @ jac[9:12]
        gain_dx, bias_dx = np.zeros((27, self._n)), np.zeros((3, self._n))
        self._place(gain_dx, stage["muscles.gain"])
        self._place(bias_dx, stage["muscles.bias"])
        pm = self.muscles.partials(t, x[15:15 + self._n_act], sig)
        rows = jac[15:15 + self._n_act]
        rows[:, 15:15 + self._n_act] += pm.dx_dx
        du = pm.dx_du
        rows += du["muscles.gain"] @ gain_dx + du["muscles.bias"] @ bias_dx \
            + du["model_a.pid.torque_rate"] @ rate_dx
        return jac

    def signals(self, state_signals: dict) -> dict:
        """The signals of the last call, added to ``state_signals`` (the state's copies, a
        dict the caller hands over): those :meth:`System.signals
        <sts_pin.system.System.signals>` gives at the same point."""
        comb, acc_v, demand, acc_a, *muscle = self._last
        sig = state_signals
        sig["comb.position"] = np.array(comb[:2])
        sig["comb.velocity"] = np.array(comb[2:])
        sig["model_a.pid.torque"] = demand.copy()
        if muscle:
            torque, G, b, rate = muscle
            sig.update({"model_v.acceleration": acc_v, "model_a.acceleration": acc_a,
                        "muscles.torque": torque, "muscles.gain": G, "muscles.bias": b,
                        "model_a.pid.torque_rate": rate})
        return sig
