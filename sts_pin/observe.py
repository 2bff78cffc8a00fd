"""Derived outputs of the system's states: COMs, torques, seat and ground forces, centre of pressure.

One :class:`Observer` per run evaluates them at any list of (t, state) pairs, so the output grid
(:func:`sts_pin.results.label`) and the peak and event search on the solver's own steps and dense
output (:mod:`sts_pin.summary`) read the same numbers.
"""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np

UNLOADED_FORCE = 1.0
"""Below this vertical ground load (N) the centre of pressure is undefined ("foot unloaded")."""


GROUPS = {
    "comb": ("comb",),
    "com_v": ("com_v",),
    "com_a": ("com_a", "com_a_vel"),
    "torques": ("tau_pid", "tau_net", "tau_subject", "tau_assist", "power_pid", "power_net"),
    "seat": ("seat_force",),
    "reactions": ("joint_forces", "grf", "cop_x", "loaded", "coupling_deformation", "foot_tilt"),
    "cushion": ("cushion_v", "cushion_a"),
}
"""The outputs that are computed together (one pass over the samples each); the state copies
(``angles_v``, ``rates_a``, …) come with every group."""
_GROUP_OF = {key: group for group, keys in GROUPS.items() for key in keys}


class Observer:
    """Outputs of ``system`` as named arrays over time (angles in rad, SI units)."""

    def __init__(self, system):
        self.system = system

    def series(self, t: np.ndarray, X: np.ndarray, groups=None) -> dict[str, np.ndarray]:
        """Outputs at times ``t`` (n,) of states ``X`` (n_states × n): all of them, or the state
        copies and those of ``groups`` (names in :data:`GROUPS`) alone, the same numbers."""
        system = self.system
        need = set(GROUPS) if groups is None else set(groups)
        t = np.atleast_1d(np.asarray(t, dtype=float))
        parts = system.unpack(X)
        qv, vv, qa, va, z = (parts[k].T for k in ("q_v", "v_v", "q_a", "v_a", "integral"))
        mv, ma = system.model_v, system.model_a
        n = t.size
        out = {"time": t, "angles_v": qv, "angles_a": qa, "rates_v": vv, "rates_a": va, "integral": z}
        if "cushion" in need:
            out["cushion_v"], out["cushion_a"] = mv.cushion.fraction(qv), ma.cushion.fraction(qa)
        want_comb, want_com_v, want_com_a = "comb" in need, "com_v" in need, "com_a" in need
        want_reactions = "reactions" in need
        want_torques = want_reactions or "torques" in need  # the reactions need model-A's drive
        want_seat = want_reactions or "seat" in need
        if want_torques:
            tau_pid, tau_net, tau_subject, tau_assist = (np.zeros((n, 3)) for _ in range(4))
            subject, device = system.subject_torque_signal, system.has("assist")
            wanted = ("model_a.pid.torque", system.torque_signal, subject) + (("assist.torque",) if device else ())
        if want_comb:
            comb = np.empty((n, 2))
        if want_com_v:
            com_v = np.empty((n, 2))
        if want_com_a:
            com_a, com_a_vel = np.empty((n, 2)), np.empty((n, 2))
        if want_seat:
            seat_force = np.empty(n)
        if want_reactions:
            grf, moment, joint_forces = np.empty((n, 2)), np.empty(n), np.empty((n, 8))
        compliant = getattr(ma, "compliant", False)
        if compliant:  # the models' own coordinates (12 positions, 12 rates)
            xv = X[system.layout.slices[mv.name]].T
            xa = X[system.layout.slices[ma.name]].T
            half = xa.shape[1] // 2
            deformation, foot_tilt = np.empty((n, 8)), xa[:, 2].copy()  # foot_z: its absolute angle
        trajectory, torque_signal = system.trajectory, system.torque_signal
        if want_comb:
            comb[:] = trajectory.sample(t)[:, :2]
        if want_torques:
            # the drive of model-A: the PID torque, or the muscles' torque in a run with muscles
            drives = system.signal_series(t, X, wanted)
            tau_pid[:], tau_subject[:] = drives["model_a.pid.torque"], drives[subject]
            if device:
                tau_assist[:] = drives["assist.torque"]
            drive = drives[torque_signal]
            if not compliant:
                tau_net[:] = ma.net_torque_series(qa, va, drive)
        body_v, body_a = mv.body, ma.body
        for k in range(n):
            if compliant:
                ca, cva = xa[k, :half], xa[k, half:]
                if want_com_v:
                    com_v[k] = mv.body.com(xv[k, :half])
                if want_com_a:
                    c_a, J_a, _ = ma.body.com_jacobian(ca)
                    com_a[k], com_a_vel[k] = c_a, J_a @ cva
                if want_torques:
                    tau_net[k] = ma.net_torque(qa[k], va[k], drive[k])
                if want_seat:
                    seat_force[k] = ma.seat_force(ca, cva)[0]
                if want_reactions:
                    forces, moment[k], delta = ma.reactions(ca, cva)
                    joint_forces[k], grf[k], deformation[k] = forces.ravel(), forces[3], delta.ravel()
                continue
            q, v = qa[k], va[k]
            if want_com_v:
                com_v[k] = body_v.com(qv[k])
            if want_com_a:
                cx, cy, J_a = body_a.com_values(q)
                com_a[k], com_a_vel[k] = (cx, cy), J_a @ v
            if want_reactions:  # seat force and acceleration in one pass, from the net torque
                seat_force[k], acc = ma.seat_and_acceleration(q, v, tau_net[k])
                forces, moment[k] = body_a.reaction_forces(q, v, acc, seat_force[k])
                joint_forces[k], grf[k] = forces.ravel(), forces[3]
                continue
            if want_seat:
                seat_force[k] = ma.seat_force(q, v)[0]
        if want_comb:
            out["comb"] = comb
        if want_com_v:
            out["com_v"] = com_v
        if want_com_a:
            out["com_a"], out["com_a_vel"] = com_a, com_a_vel
        if want_torques:
            out.update(tau_pid=tau_pid, tau_net=tau_net, tau_subject=tau_subject, tau_assist=tau_assist,
                       power_pid=tau_pid * va + 0.0, power_net=tau_net * va + 0.0)
        if want_seat:
            out["seat_force"] = seat_force
        if want_reactions:
            loaded = grf[:, 1] >= UNLOADED_FORCE
            out.update(grf=grf, joint_forces=joint_forces, loaded=loaded,
                       cop_x=np.where(loaded, moment / np.where(loaded, grf[:, 1], 1.0), np.nan))
            if compliant:
                out["coupling_deformation"], out["foot_tilt"] = deformation, foot_tilt
        return out

    def at(self, t: float, x: np.ndarray) -> "Sample":
        """Outputs at one time (arrays keep a leading length-1 axis), each group computed when
        first read: a peak or crossing search reads one or two outputs per time."""
        return Sample(self, t, x)


class Sample(Mapping):
    """The outputs of one (t, x), computed by group on first access (see :data:`GROUPS`)."""

    def __init__(self, observer: Observer, t: float, x: np.ndarray):
        self._observer, self._t = observer, np.array([t])
        self._x = np.asarray(x, dtype=float)[:, None]
        self._out: dict[str, np.ndarray] = {}
        self._done: set[str] = set()

    def __getitem__(self, key: str) -> np.ndarray:
        if key not in self._out:
            group = _GROUP_OF.get(key)
            if group in self._done or (group is None and self._out):
                raise KeyError(key)  # an output this run does not have
            # a state copy (group None) comes with any group, and with none
            self._out.update(self._observer.series(self._t, self._x, groups=(group,) if group else ()))
            self._done.add(group)
        return self._out[key]

    def _everything(self) -> dict[str, np.ndarray]:
        missing = set(GROUPS) - self._done
        if missing:
            self._out.update(self._observer.series(self._t, self._x, groups=missing))
            self._done |= missing
        return self._out

    def __iter__(self):
        return iter(self._everything())

    def __len__(self) -> int:
        return len(self._everything())
