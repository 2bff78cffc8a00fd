"""Subjects other than the thesis's: scale the body, the foot, COMB and the controllers.

:func:`scale_subject` turns a config for one subject (by default the thesis's: 1.72 m,
72.6 kg, the trunk on one leg) into the config of another, every value concrete, so a scaled
run is an ordinary run and its ``scenario.toml`` repeats it. The rule, with k_L = H / H₀ the
length scale and k_M the mass scale of the chain:

- segment lengths and COM positions × k_L; masses × M / M₀ (the legs' also × legs / legs₀);
  inertias × (mass factor) · k_L², i.e. as m L²;
- the foot (``foot.length``, ``foot.heel_behind_ankle``) × k_L; the seat height follows from
  the scaled seated posture at build time;
- COMB's start and end move with the body through the same postures: the seated and standing
  postures of the reference subject on its own COMB ends are kept, and the ends shift by how
  much the scaled body's COM differs from the reference's in those postures (exactly zero for
  the reference itself);
- the controllers keep their closed-loop dynamics (natural frequencies, damping ratios) and so
  their tracking quality: every joint-space gain and damping (PID K_P, K_D, K_I, physiological
  damping, learned damping R3, cushion C2 and R2) scales with the joint-space inertia,
  k_M k_L²; every gain acting on the COM or the hip point (C_P, R_D, the seat, the seat plan's
  hip PD) with the mass, k_M. Movement timing is kept (durations, seat-off plan).
- the nine muscles: optimal fibre and tendon slack lengths and the fitted musculotendon
  lengths and moment arms (``geometry_scale``) × k_L, as OpenSim's scale tool does for a uniform
  scale; max isometric forces × M / M₀, because muscle volume grows as mass × height (Handsfield
  et al. 2014, J Biomech 47:631) and PCSA = volume / l_opt. Their torque capacity then grows as
  M·H, as the torques the body needs do. The thesis's muscle unit: its moment arm × k_L.

Scaling to the config's own height, mass and legs returns it unchanged.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .params import LINKS, ParameterError, SimulationConfig, _in_range

HEIGHT_RANGE = (1.0, 2.3)
"""Subject heights that may be scaled to, m."""
MASS_RANGE = (20.0, 250.0)
"""Subject masses that may be scaled to, kg."""


def _scaled(obj, factors: dict[str, float]):
    """``obj`` with each named float (or tuple of floats) field multiplied by its factor."""
    changes = {}
    for name, k in factors.items():
        if not hasattr(obj, name):
            continue
        value = getattr(obj, name)
        changes[name] = tuple(v * k for v in value) if isinstance(value, tuple) else value * k
    return dataclasses.replace(obj, **changes)


def _postures(config: SimulationConfig):
    """Seated and standing postures of ``config``'s own subject on its own COMB ends."""
    from .body import Body
    from .posture import closest_posture, com_ik_fixed_ankle

    body = Body(config.body)
    lo = np.radians(config.model_v.limits.min_deg)
    hi = np.radians(config.model_v.limits.max_deg)
    dmax = np.radians(config.model_v.limits.max_deformation_deg)
    start, end = np.array(config.trajectory.start), np.array(config.trajectory.end)
    seated = com_ik_fixed_ankle(body, start, np.radians(config.initial.ankle_deg), lo, hi)
    if seated.residual > 1e-6:
        seated = closest_posture(body, start, lo, hi)
    standing = closest_posture(body, end, lo - dmax, hi + dmax)
    return body, seated.q, standing.q


def scale_subject(config: SimulationConfig, height: float | None = None, mass: float | None = None,
                  legs: int | None = None) -> SimulationConfig:
    """``config`` rescaled to a subject of ``height`` (m), ``mass`` (kg) and ``legs`` (1 or 2)."""
    body = config.body
    height = body.stature if height is None else height
    mass = body.subject_mass if mass is None else mass
    legs = body.legs if legs is None else legs
    _in_range("subject.height", height, *HEIGHT_RANGE, "m")
    _in_range("subject.mass", mass, *MASS_RANGE, "kg")
    if legs not in (1, 2) or isinstance(legs, bool):
        raise ParameterError(f"subject.legs must be 1 or 2, got {legs!r}")
    if (height, mass, legs) == (body.stature, body.subject_mass, body.legs):
        return config
    if config.trajectory_csv is not None:
        raise ParameterError("subject scaling cannot move a trajectory CSV's COMB (it is in metres "
                             "for one subject): scale the file, or use the parametric COMB")
    kl, km, kleg = height / body.stature, mass / body.subject_mass, legs / body.legs
    links = []
    for link in body.links:
        f = km * (kleg if link.name != "hat" else 1.0)
        links.append(dataclasses.replace(
            link, mass=link.mass * f, length=link.length * kl, com_x=link.com_x * kl,
            inertia=tuple(i * f * kl * kl for i in link.inertia)))
    new_body = dataclasses.replace(body, links=tuple(links), subject_mass=mass, stature=height, legs=legs)
    k_mass = new_body.total_mass / body.total_mass
    k_joint = k_mass * kl * kl

    ref_body, q_seated, q_standing = _postures(config)
    from .body import Body
    scaled = Body(new_body)
    start = np.array(config.trajectory.start) + scaled.com(q_seated) - ref_body.com(q_seated)
    end = np.array(config.trajectory.end) + scaled.com(q_standing) - ref_body.com(q_standing)
    trajectory = dataclasses.replace(config.trajectory, start=tuple(float(v) for v in start),
                                     end=tuple(float(v) for v in end))

    joint = {"learned_damping": k_joint, "physiological_damping": k_joint}
    cushion = {"stiffness": k_joint, "damping": k_joint}
    mv = config.model_v
    mv = _scaled(mv, {"com_stiffness": k_mass, "com_damping": k_mass, **joint})
    mv = dataclasses.replace(mv, cushion=_scaled(mv.cushion, cushion))
    if hasattr(mv, "seat_plan"):
        mv = dataclasses.replace(mv, seat_plan=_scaled(mv.seat_plan, {
            "stiffness": k_mass, "damping": k_mass, "lift_speed": kl}))
    ma = config.model_a
    ma = _scaled(ma, joint)
    muscles = _scaled(ma.muscles, {"max_isometric_force": mass / body.subject_mass,
                                   "optimal_fiber_length": kl, "tendon_slack_length": kl,
                                   "geometry_scale": kl})
    ma = dataclasses.replace(ma, muscles=muscles,
                             alternate_hill=_scaled(ma.alternate_hill, {"moment_arm": kl}),
                             cushion=_scaled(ma.cushion, cushion),
                             pid=_scaled(ma.pid, {"kp": k_joint, "kd": k_joint, "ki": k_joint}),
                             seat=_scaled(ma.seat, {"stiffness": k_mass, "damping": k_mass}))
    foot = _scaled(config.foot, {"length": kl, "heel_behind_ankle": kl})
    try:
        return config.replace(body=new_body, trajectory=trajectory, model_v=mv, model_a=ma, foot=foot)
    except ParameterError as exc:
        raise ParameterError(f"a {height:g} m, {mass:g} kg subject is out of a parameter's range: {exc}") from None


def describe(config: SimulationConfig) -> dict:
    """The subject a config stands for (reported in ``summary.json``)."""
    body = config.body
    return {"height_m": body.stature, "mass_kg": body.subject_mass, "legs": body.legs,
            "chain_mass_kg": body.total_mass,
            "links": {name: {"mass_kg": body.link(name).mass, "length_m": body.link(name).length}
                      for name in LINKS}}
