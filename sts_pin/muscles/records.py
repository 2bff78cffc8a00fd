"""Muscle outputs of a run: the ``muscles.csv`` table and the ``summary.json["muscles"]`` block."""
from __future__ import annotations

import numpy as np

from ..params import JOINTS

HILL_COLUMNS = ("excitation", "activation", "fibre_length", "fibre_velocity", "force")
"""Per-muscle columns of ``muscles.csv`` for ``hill``: excitation and activation (0-1), fibre
length (m), fibre velocity (m/s, lengthening positive), tendon force (N)."""
ALTERNATE_COLUMNS = ("contractile_effort", "ce_velocity", "series_force", "parallel_force", "force",
                     "gto_force", "spindle_force", "spindle_stretch")
"""Per-joint columns of ``muscles.csv`` for ``alternate-hill`` (eq 5-12): contractile effort Se
(N), contractile-element velocity p22/m (m/s), series force q25/c_s, parallel force q31/c_p,
total force (N), GTO force q27/c_gto, spindle force q42/c_sr, spindle stretch q40/c_sp (N)."""
SHORTFALL_TOLERANCE = 0.5
"""A torque demand missed by more than this (N m) counts as a shortfall (and a reserve actuator
giving more than this counts as used)."""


def record_muscles(system, time: np.ndarray, states: np.ndarray, tau_pid: np.ndarray) -> dict | None:
    """Per-muscle time series of a run (None without muscles): {signal: N × n_muscles}."""
    mus = system.muscles
    if mus is None:
        return None
    own = states[:, system.layout.slices[mus.name]]
    q = system.state_signal(states.T, "model_a.q").T
    v = system.state_signal(states.T, "model_a.v").T
    rate = "model_a.pid.torque_rate"
    if rate in mus.inputs:   # the anticipating rule reads the PID's rate
        rows = [mus.record(own[k], q[k], v[k], tau_pid[k], system.signals(float(t), x, (rate,))[rate])
                for k, (t, x) in enumerate(zip(time, states))]
    else:
        rows = [mus.record(own[k], q[k], v[k], tau_pid[k]) for k in range(len(time))]
    out = {key: np.array([r[key] for r in rows]) for key in rows[0]}
    out["model"] = mus.model
    out["names"] = tuple(mus.names)
    out["reserves"] = bool(getattr(mus, "reserves", False))
    geometry = getattr(mus, "geometry", None)
    if geometry is not None:          # the joint ranges the lengths were fitted over
        lo, hi = geometry.range[:, 0], geometry.range[:, 1]
        out["outside_fit"] = (q < lo) | (q > hi)
        out["fit_range_deg"] = {j: (float(np.degrees(a)), float(np.degrees(b)))
                                for j, a, b in zip(JOINTS, lo, hi)}
    return out


def muscle_table(rec: dict, time: np.ndarray) -> tuple[list[str], dict[str, np.ndarray]]:
    """Columns and data of ``muscles.csv``."""
    kinds = HILL_COLUMNS if rec["model"] == "hill" else ALTERNATE_COLUMNS
    columns, table = ["time"], {"time": time}
    for i, name in enumerate(rec["names"]):
        for kind in kinds:
            col = f"{name}_{kind}"
            columns.append(col)
            table[col] = rec[kind][:, i]
    if rec["model"] == "hill":
        for kind in ("shortfall", "reserve"):
            for j, joint in enumerate(JOINTS):
                col = f"{joint}_{kind}"
                columns.append(col)
                table[col] = rec[kind][:, j]
    return columns, table


def muscle_summary(rec: dict | None, time: np.ndarray) -> dict | None:
    """Peak force (and activation) per muscle with times, and torque shortfalls."""
    if rec is None:
        return None
    out = {"model": rec["model"], "per_muscle": {}}
    for i, name in enumerate(rec["names"]):
        f = rec["force"][:, i]
        k = int(np.argmax(np.abs(f)))
        entry = {"peak_force_N": float(f[k]), "peak_force_time": float(time[k])}
        if rec["model"] == "hill":
            a = rec["activation"][:, i]
            ka = int(np.argmax(a))
            entry.update(peak_activation=float(a[ka]), peak_activation_time=float(time[ka]),
                         min_activation=float(a.min()))
        else:
            for key in ("gto_force", "spindle_force"):
                s = rec[key][:, i]
                ks = int(np.argmax(np.abs(s)))
                entry[f"peak_{key}_N"] = float(s[ks])
                entry[f"peak_{key}_time"] = float(time[ks])
        out["per_muscle"][name] = entry
    if rec["model"] == "hill":
        out["shortfall"] = shortfalls(rec["shortfall"], time)
        out["reserve_actuators"] = rec["reserves"]
        if out["reserve_actuators"]:
            out["reserve"] = shortfalls(rec["reserve"], time)
            out["reserve"]["note"] = ("torque of the ideal reserve actuator at each joint, which "
                                      "supplies the shortfall (same sign convention), N m")
    if "outside_fit" in rec:
        out["outside_geometry_fit"] = {
            joint: intervals(time, rec["outside_fit"][:, j]) for j, joint in enumerate(JOINTS)}
        out["outside_geometry_fit"]["note"] = (
            "times when a joint angle lies outside the range the musculotendon lengths were "
            "fitted over (sts_pin/data: " + ", ".join(
                f"{j} {a:g} to {b:g} deg" for j, (a, b) in rec["fit_range_deg"].items())
            + "; the .osim's own hip range ends at 120 deg): lengths and moment arms there are "
            "polynomial extrapolations")
    return out


def spans_text(spans, limit: int = 4) -> str:
    """``0.77-1.64 s, …``: at most ``limit`` intervals, then how many more and their total time."""
    shown = ", ".join(f"{a:.2f}-{b:.2f} s" for a, b in spans[:limit])
    if len(spans) <= limit:
        return shown
    total = sum(b - a for a, b in spans)
    return f"{shown}, and {len(spans) - limit} more ({len(spans)} intervals, {total:.2f} s in all)"


def joint_peaks_text(block: dict, digits: int = 0) -> list[str]:
    """``ankle up to +91 N m at 1.02 s (0.77-1.64 s)`` for each joint of a shortfall or reserve
    block (:func:`shortfalls`) with intervals."""
    return [f"{joint} up to {block[joint]['peak_N_m']:+.{digits}f} N m at "
            f"{block[joint]['peak_time']:.2f} s ({spans_text(block[joint]['intervals'])})"
            for joint in JOINTS if block[joint]["intervals"]]


def reserve_warning(muscles: dict | None) -> str | None:
    """One line naming each joint whose reserve actuator was used, with its peak and intervals."""
    reserve = (muscles or {}).get("reserve")
    if not reserve:
        return None
    used = joint_peaks_text(reserve)
    if not used:
        return None
    return ("the muscles fell short of the PID demand and the reserve actuators supplied the rest: "
            + "; ".join(used) + " (model_a.muscles.reserve_actuators)")


def shortfalls(short: np.ndarray, time: np.ndarray) -> dict:
    """Per joint: intervals where |demand − muscle torque| > SHORTFALL_TOLERANCE, and the peak."""
    out = {}
    for j, joint in enumerate(JOINTS):
        s = short[:, j]
        k = int(np.argmax(np.abs(s)))
        out[joint] = {"intervals": intervals(time, np.abs(s) > SHORTFALL_TOLERANCE),
                      "peak_N_m": float(s[k]), "peak_time": float(time[k])}
    out["note"] = ("demanded PID torque the muscles could not give (positive: more dorsiflexion / "
                   "extension / flexion was asked for than they reach), N m")
    return out


def intervals(time: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    """[start, end] sample times of each run of consecutive True samples."""
    idx = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    return [(float(time[a]), float(time[b - 1])) for a, b in zip(idx[::2], idx[1::2])]
