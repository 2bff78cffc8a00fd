"""Derived outputs of the system's states: COMs, torques, seat and ground forces, centre of pressure.

One :class:`Observer` per run evaluates them at any list of (t, state) pairs, so the output grid
(:func:`sts_pin.results.label`) and the peak and event search on the solver's own steps and dense
output (:mod:`sts_pin.summary`) read the same numbers.
"""
from __future__ import annotations

import numpy as np

UNLOADED_FORCE = 1.0
"""Below this vertical ground load (N) the centre of pressure is undefined ("foot unloaded")."""


class Observer:
    """Outputs of ``system`` as named arrays over time (angles in rad, SI units)."""

    def __init__(self, system):
        self.system = system

    def series(self, t: np.ndarray, X: np.ndarray) -> dict[str, np.ndarray]:
        """Outputs at times ``t`` (n,) of states ``X`` (n_states × n)."""
        system = self.system
        t = np.atleast_1d(np.asarray(t, dtype=float))
        parts = system.unpack(X)
        qv, vv, qa, va, z = (parts[k].T for k in ("q_v", "v_v", "q_a", "v_a", "integral"))
        mv, ma = system.model_v, system.model_a
        n = t.size
        tau_pid, tau_net, tau_subject, tau_assist = (np.zeros((n, 3)) for _ in range(4))
        subject, device = system.subject_torque_signal, system.has("assist")
        comb, com_v, com_a, com_a_vel, grf = (np.empty((n, 2)) for _ in range(5))
        seat_force, moment = np.empty(n), np.empty(n)
        joint_forces = np.empty((n, 8))
        compliant = getattr(ma, "compliant", False)
        if compliant:  # the models' own coordinates (12 positions, 12 rates)
            xv = X[system.layout.slices[mv.name]].T
            xa = X[system.layout.slices[ma.name]].T
            half = xa.shape[1] // 2
            deformation, foot_tilt = np.empty((n, 8)), xa[:, 2].copy()  # foot_z: its absolute angle
        for k in range(n):
            comb[k] = system.trajectory(float(t[k]))[:2]
            if compliant:
                ca, cva = xa[k, :half], xa[k, half:]
                com_v[k] = mv.body.com(xv[k, :half])
                c_a, J_a, _ = ma.body.com_jacobian(ca)
                com_a[k], com_a_vel[k] = c_a, J_a @ cva
                sig = system.signals(float(t[k]), X[:, k])
                tau_pid[k], tau_drive = sig["model_a.pid.torque"], sig[system.torque_signal]
                tau_subject[k] = sig[subject]
                tau_net[k] = ma.net_torque(qa[k], va[k], tau_drive)
                seat_force[k] = ma.seat_force(ca, cva)[0]
                forces, moment[k], delta = ma.reactions(ca, cva)
                joint_forces[k], grf[k], deformation[k] = forces.ravel(), forces[3], delta.ravel()
                continue
            com_v[k] = mv.body.com(qv[k])
            c_a, J_a = ma.body.com_jacobian(qa[k])
            com_a[k], com_a_vel[k] = c_a, J_a @ va[k]
            # the drive of model-A: the PID torque, or the muscles' torque in a run with muscles
            sig = system.signals(float(t[k]), X[:, k])
            tau_pid[k], tau_drive = sig["model_a.pid.torque"], sig[system.torque_signal]
            tau_subject[k] = sig[subject]
            if device:
                tau_assist[k] = sig["assist.torque"]
            tau_net[k] = ma.net_torque(qa[k], va[k], tau_drive)
            seat_force[k] = ma.seat_force(qa[k], va[k])[0]
            acc = ma.acceleration(qa[k], va[k], tau_drive)
            forces, moment[k] = ma.body.reaction_forces(qa[k], va[k], acc, seat_force[k])
            joint_forces[k], grf[k] = forces.ravel(), forces[3]
        loaded = grf[:, 1] >= UNLOADED_FORCE
        cop_x = np.where(loaded, moment / np.where(loaded, grf[:, 1], 1.0), np.nan)
        out = {"time": t, "angles_v": qv, "angles_a": qa, "rates_v": vv, "rates_a": va,
                "integral": z, "tau_pid": tau_pid, "tau_net": tau_net,
                "tau_subject": tau_subject, "tau_assist": tau_assist,
                "power_pid": tau_pid * va + 0.0, "power_net": tau_net * va + 0.0,
                "comb": comb, "com_v": com_v, "com_a": com_a, "com_a_vel": com_a_vel,
                "seat_force": seat_force, "grf": grf, "joint_forces": joint_forces, "cop_x": cop_x, "loaded": loaded,
                "cushion_v": mv.cushion.fraction(qv), "cushion_a": ma.cushion.fraction(qa)}
        if compliant:
            out["coupling_deformation"], out["foot_tilt"] = deformation, foot_tilt
        return out

    def at(self, t: float, x: np.ndarray) -> dict[str, np.ndarray]:
        """Outputs at one time (arrays keep a leading length-1 axis)."""
        return self.series(np.array([t]), np.asarray(x, dtype=float)[:, None])
