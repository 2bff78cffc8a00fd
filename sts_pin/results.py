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

UNLOADED_FORCE = 1.0
"""Below this vertical ground load (N) the centre of pressure is undefined ("foot unloaded")."""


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
        return Tables(angles=angles, torques=torques, com=com, summary=self.summary)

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


def intervals(time: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    """[start, end] times of each run of consecutive True samples."""
    out = []
    idx = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    for a, b in zip(idx[::2], idx[1::2]):
        out.append((float(time[a]), float(time[b - 1])))
    return out


def _peak(time, values, fn):
    i = int(fn(values))
    return {"value": float(values[i]), "time": float(time[i])}


def sit_to_stand_events(time, com_a, com_a_vel, seat_force, angles_a, seat_enabled) -> dict:
    """Movement onset, seat-off, end of rise, peak COM velocities and peak trunk flexion.

    - onset: first sample where the COM-A speed exceeds 5 % of its peak;
    - seat-off: first sample after onset with zero seat force (None without a seat or contact);
    - end of rise: first sample after the peak vertical COM-A velocity where it falls below 5 %
      of that peak;
    - trunk flexion: HAT inclination from vertical, θ_ankle + θ_knee + θ_hip − 90°, positive
      forward (the person faces −x).
    """
    speed = np.hypot(com_a_vel[:, 0], com_a_vel[:, 1])
    onset_i = int(np.argmax(speed > 0.05 * speed.max())) if speed.max() > 0 else 0
    seat_off = None
    if seat_enabled and seat_force[0] > 0:
        off = np.flatnonzero((seat_force <= 0) & (np.arange(len(time)) >= onset_i))
        seat_off = float(time[off[0]]) if off.size else None
    vy = com_a_vel[:, 1]
    ipk = int(np.argmax(vy))
    after = np.flatnonzero((vy < 0.05 * vy[ipk]) & (np.arange(len(time)) > ipk))
    end_of_rise = float(time[after[0]]) if after.size else None
    trunk = np.degrees(angles_a.sum(axis=1)) - 90.0
    return {
        "onset": float(time[onset_i]),
        "seat_off": seat_off,
        "end_of_rise": end_of_rise,
        "peak_forward_com_velocity": {"value_m_s": float(-com_a_vel[:, 0].min()),
                                      "time": float(time[int(np.argmin(com_a_vel[:, 0]))])},
        "peak_vertical_com_velocity": {"value_m_s": float(vy[ipk]), "time": float(time[ipk])},
        "peak_trunk_flexion": {"value_deg": float(trunk.max()), "time": float(time[int(np.argmax(trunk))])},
    }


def peak_torques(time, tau, subject_mass) -> dict:
    out = {}
    for i, j in enumerate(JOINTS):
        hi, lo = _peak(time, tau[:, i], np.argmax), _peak(time, tau[:, i], np.argmin)
        out[j] = {"max_N_m": hi["value"], "max_time": hi["time"],
                  "max_N_m_per_kg": hi["value"] / subject_mass,
                  "min_N_m": lo["value"], "min_time": lo["time"],
                  "min_N_m_per_kg": lo["value"] / subject_mass}
    return out
