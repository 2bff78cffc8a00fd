"""Labelled results of a run: named arrays, the summary, and the output folder writer."""
from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .params import JOINTS
from .tables import FILES, Tables, write_csv



@dataclass
class Result:
    """Everything a run produced, sampled on the output grid. Angles in rad, SI units.

    Arrays are N×3 over (ankle, knee, hip) or N×2 over (x, y) unless noted.
    """

    time: np.ndarray
    state_labels: list[str]
    states: np.ndarray
    """N × n_states, columns named by ``state_labels`` (e.g. ``model_a.pid.integral[knee]``)."""
    angles_v: np.ndarray
    angles_a: np.ndarray
    rates_v: np.ndarray
    rates_a: np.ndarray
    tau_pid: np.ndarray
    """PID output (τ)_CR, eq 32, N m."""
    tau_net: np.ndarray
    """Net joint torque of model-A, eq 29-31, N m."""
    power_pid: np.ndarray
    """eq 33, W."""
    power_net: np.ndarray
    """eq 34, W."""
    comb: np.ndarray
    com_v: np.ndarray
    com_a: np.ndarray
    com_a_vel: np.ndarray
    seat_force: np.ndarray
    """Vertical seat force on the body, N (N,)."""
    grf: np.ndarray
    """Ground reaction force on the foot (x, y), N."""
    cop_x: np.ndarray
    """Centre of pressure x, m; NaN while the foot is unloaded (N,)."""
    cushion_v: np.ndarray
    """Cushion deformation of model-V as a fraction of its maximum, (N, 3)."""
    cushion_a: np.ndarray
    muscles: dict | None = None
    """Per-muscle time series ({signal: N × n_muscles}, see sts_pin.muscles.records), or None."""
    summary: dict = field(default_factory=dict)

    def state(self, label: str) -> np.ndarray:
        """One state's time series, by label."""
        return self.states[:, self.state_labels.index(label)]

    def tables(self) -> Tables:
        deg = np.degrees
        angles = {"time": self.time}
        for key, arr in (("V", self.angles_v), ("A", self.angles_a)):
            for i, j in enumerate(JOINTS):
                angles[f"{j}_{key}"] = deg(arr[:, i])
        for key, arr in (("V", self.rates_v), ("A", self.rates_a)):
            for i, j in enumerate(JOINTS):
                angles[f"{j}_{key}_vel"] = deg(arr[:, i])
        torques = {"time": self.time}
        for name, arr in (("pid", self.tau_pid), ("net", self.tau_net),
                          ("pid_power", self.power_pid), ("net_power", self.power_net)):
            for i, j in enumerate(JOINTS):
                torques[f"{j}_{name}"] = arr[:, i]
        com = {"time": self.time, "comb_x": self.comb[:, 0], "comb_y": self.comb[:, 1],
               "com_v_x": self.com_v[:, 0], "com_v_y": self.com_v[:, 1],
               "com_a_x": self.com_a[:, 0], "com_a_y": self.com_a[:, 1],
               "com_a_vx": self.com_a_vel[:, 0], "com_a_vy": self.com_a_vel[:, 1],
               "seat_fy": self.seat_force, "grf_x": self.grf[:, 0], "grf_y": self.grf[:, 1],
               "cop_x": self.cop_x}
        muscles = None
        if self.muscles is not None:
            from .muscles.records import muscle_table
            muscles = muscle_table(self.muscles, self.time)[1]
        return Tables(angles=angles, torques=torques, com=com, summary=self.summary, muscles=muscles)

    def write(self, directory: str | Path) -> Path:
        """Write the CSVs, ``summary.json`` and the OpenSim files into ``directory``.

        Everything goes into a temporary folder beside it first and is moved in only once all of
        it has been written, so a failure leaves no partial output.
        """
        from . import opensim

        directory = Path(directory)
        directory.parent.mkdir(parents=True, exist_ok=True)
        tables = self.tables()
        tmp = Path(tempfile.mkdtemp(prefix=f".{directory.name}.", dir=directory.parent))
        try:
            for key, (name, columns) in FILES.items():
                write_csv(tmp / name, columns, getattr(tables, key))
            if self.muscles is not None:
                from .muscles.records import muscle_table
                write_csv(tmp / "muscles.csv", *muscle_table(self.muscles, self.time))
            opensim.write_mot(tmp / "motion.mot", tables)
            opensim.write_sto(tmp / "moments.sto", tables)
            (tmp / "summary.json").write_text(json.dumps(_jsonable(self.summary), indent=2) + "\n")
            if not directory.exists():
                os.replace(tmp, directory)
            else:
                for f in tmp.iterdir():
                    os.replace(f, directory / f.name)
                tmp.rmdir()
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)
        return directory


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        return None if not math.isfinite(float(obj)) else float(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def label(system, init, sol, stats: dict, config) -> "Result":
    """The labelled :class:`Result` of a solve: derived torques, forces and the summary."""
    from .muscles.records import record_muscles
    from .summary import UNLOADED_FORCE, build_summary

    t = sol.t
    X = sol.y.T
    parts = system.unpack(sol.y)
    qv, vv, qa, va, z = (parts[k].T for k in ("q_v", "v_v", "q_a", "v_a", "integral"))
    mv, ma, pid = system.model_v, system.model_a, system.pid
    n = t.size
    tau_pid, tau_net = np.empty((n, 3)), np.empty((n, 3))
    comb, com_v, com_a, com_a_vel, grf = (np.empty((n, 2)) for _ in range(5))
    seat_force, moment = np.empty(n), np.empty(n)
    for k in range(n):
        c = system.trajectory(float(t[k]))
        comb[k] = c[:2]
        com_v[k] = mv.body.com(qv[k])
        c_a, J_a = ma.body.com_jacobian(qa[k])
        com_a[k], com_a_vel[k] = c_a, J_a @ va[k]
        sig = system.signals(float(t[k]), X[k])
        tau_pid[k], tau_drive = sig["model_a.pid.torque"], sig[system.torque_signal]
        tau_net[k] = ma.net_torque(qa[k], va[k], tau_drive)
        seat_force[k] = ma.seat_force(qa[k], va[k])[0]
        acc = ma.acceleration(qa[k], va[k], tau_drive)
        grf[k], moment[k] = ma.body.ground_reaction(qa[k], va[k], acc, seat_force[k])
    loaded = grf[:, 1] >= UNLOADED_FORCE
    cop_x = np.where(loaded, moment / np.where(loaded, grf[:, 1], 1.0), np.nan)
    heel = ma.body.ankle_position[0] + config.foot.heel_behind_ankle
    result = Result(
        time=t, state_labels=list(system.layout.labels), states=X,
        angles_v=qv, angles_a=qa, rates_v=vv, rates_a=va, tau_pid=tau_pid, tau_net=tau_net,
        power_pid=tau_pid * va, power_net=tau_net * va, comb=comb, com_v=com_v, com_a=com_a,
        com_a_vel=com_a_vel, seat_force=seat_force, grf=grf, cop_x=cop_x,
        cushion_v=mv.cushion.fraction(qv), cushion_a=ma.cushion.fraction(qa),
        muscles=record_muscles(system, t, X, tau_pid))
    result.summary = build_summary(result, init, stats, config, heel, loaded)
    return result
