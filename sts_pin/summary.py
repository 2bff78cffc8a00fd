"""The run's ``summary.json``: peaks, events, centre-of-pressure intervals, start, solver, parameters."""
from __future__ import annotations

import numpy as np

from .muscles.records import muscle_summary
from .params import JOINTS, SimulationConfig

UNLOADED_FORCE = 1.0
"""Below this vertical ground load (N) the centre of pressure is undefined ("foot unloaded")."""


def build_summary(r, init, stats, config: SimulationConfig, heel: float, loaded) -> dict:
    t = r.time
    mass = config.body.subject_mass
    outside_behind = loaded & (r.cop_x > heel)
    outside_ahead = loaded & (r.cop_x < 0.0)
    track = np.degrees(np.abs(r.angles_v - r.angles_a)).max(axis=0)
    com_err = np.hypot(*(r.com_a - r.comb).T)
    deg = np.degrees
    lo_v, hi_v = init.family
    return {
        "model": "HAT on one leg of a %.1f kg subject (Table 1 masses are Dumas 2007 fractions); "
                 "rigid joints, foot fixed at GTC" % mass,
        "convention": "x posterior, y up; angles relative about z, CCW positive; standing = ankle 90, "
                      "knee 0, hip 0 deg; positive torque = ankle dorsiflexion, knee extension, hip flexion",
        "peak_net_torque": peak_torques(t, r.tau_net, mass),
        "peak_pid_torque": peak_torques(t, r.tau_pid, mass),
        "max_tracking_error_deg": dict(zip(JOINTS, track.tolist())),
        "max_com_tracking_error_m": float(com_err.max()),
        "max_cushion_fraction": {
            "model_v": dict(zip(JOINTS, r.cushion_v.max(axis=0).tolist())),
            "model_a": dict(zip(JOINTS, r.cushion_a.max(axis=0).tolist()))},
        "events": sit_to_stand_events(t, r.com_a, r.com_a_vel, r.seat_force, r.angles_a,
                                      config.model_a.seat.enabled),
        "centre_of_pressure": {
            "foot_toe_x_m": 0.0, "foot_heel_x_m": heel,
            "behind_heel_intervals": intervals(t, outside_behind),
            "ahead_of_toe_intervals": intervals(t, outside_ahead),
            "unloaded_intervals": intervals(t, ~loaded),
            "max_cop_x_m": float(np.nanmax(r.cop_x)) if loaded.any() else None,
            "min_cop_x_m": float(np.nanmin(r.cop_x)) if loaded.any() else None,
            "note": "the thesis's foot is welded to the ground; a real foot would tip whenever the "
                    "centre of pressure leaves [toe, heel]"},
        "initial": {
            "posture_deg": dict(zip(JOINTS, deg(init.q).tolist())),
            "ik_residual_m": init.ik_residual,
            "pd_sag_m": init.pd_sag,
            "static_net_torque_N_m": dict(zip(JOINTS, init.static_torque.tolist())),
            "seat_force_N": init.seat_force,
            "static_residual": init.static_residual,
            "posture_family_deg": {"lowest_ankle": dict(zip(JOINTS, deg(lo_v).tolist())),
                                   "highest_ankle": dict(zip(JOINTS, deg(hi_v).tolist()))}},
        "final_posture_deg": dict(zip(JOINTS, deg(r.angles_a[-1]).tolist())),
        "seat": {"enabled": config.model_a.seat.enabled, "height_m": init.seat_height,
                 "x_m": init.hip_x},
        "foot": {"toe_x_m": 0.0, "ankle_x_m": config.body.link("foot").length, "heel_x_m": heel},
        "muscles": muscle_summary(r.muscles, t),
        "solver": stats,
        "parameters": config.to_dict(),
    }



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
