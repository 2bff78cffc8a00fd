"""Parameters of the sit-to-stand model as frozen, validated dataclasses.

Every default is a named table of the thesis ("Muscle modelling, analysis and simulation of a
physiological motor control system", ``shared/seed``), cited by table or section. SI units and
radians inside; angles are given in degrees only where a thesis table gives them so (fields
ending in ``_deg``).

Conventions (DESIGN.md §1): world x posterior, y up; joint angles are relative D-H angles about z,
counter-clockwise positive; standing upright is ankle 90°, knee 0°, hip 0°.
"""
from __future__ import annotations

import dataclasses
import math
import typing
from dataclasses import dataclass
from typing import Any

JOINTS = ("ankle", "knee", "hip")
LINKS = ("foot", "shank", "thigh", "hat")


class ParameterError(ValueError):
    """A parameter outside its allowed range; the message names it and the range."""


def _positive(name: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ParameterError(f"{name} must be a finite number > 0, got {value!r}")


def _non_negative(name: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
        raise ParameterError(f"{name} must be a finite number >= 0, got {value!r}")


def _finite(name: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value)):
        raise ParameterError(f"{name} must be a finite number, got {value!r}")


def _per_joint(name: str, values: tuple, check) -> None:
    if len(values) != 3:
        raise ParameterError(f"{name} needs 3 values (ankle, knee, hip), got {len(values)}")
    for joint, value in zip(JOINTS, values):
        check(f"{name}[{joint}]", value)


@dataclass(frozen=True)
class Link:
    """One rigid link of the sagittal chain (thesis Table 1).

    The body x axis runs from the link's proximal joint (origin) to its distal end.
    """

    name: str
    mass: float
    """Mass, kg (Table 1)."""
    length: float
    """Length from the link origin to the next joint along body x, m (Table 1)."""
    com_x: float
    """Centre of mass along body x from the link origin, m (Dumas et al. 2007 Table 2; DESIGN.md §2)."""
    inertia: tuple[float, float, float, float, float, float]
    """(Ixx, Iyy, Izz, Ixy, Ixz, Iyz) about the COM in the body frame, kg m² (Table 1)."""

    def __post_init__(self) -> None:
        _positive(f"body.{self.name}.mass", self.mass)
        _positive(f"body.{self.name}.length", self.length)
        _finite(f"body.{self.name}.com_x", self.com_x)
        if len(self.inertia) != 6:
            raise ParameterError(f"body.{self.name}.inertia needs 6 values (Ixx, Iyy, Izz, Ixy, Ixz, Iyz)")
        for label, value in zip(("Ixx", "Iyy", "Izz"), self.inertia[:3]):
            _positive(f"body.{self.name}.inertia.{label}", value)


# Table 1. Masses are Dumas (2007) male fractions of a 72.6 kg subject: the chain is the HAT on
# ONE leg (DESIGN.md §2). COM positions (Table 1 gives none) from Dumas, Chèze & Verriest 2007
# (J Biomech 40:543, Table 2, males), as the thesis's Dumas & Wojtusch 2017 tabulate them: shank
# COM 41.0 % of its length from the knee (0.590 L from the ankle, the link origin), thigh COM
# 42.9 % from the hip (0.571 L from the knee); their small offsets off the segment axis are
# dropped (a link has only an along-axis COM). The HAT COM, 0.2610 m from the hip, is refitted so
# that the thesis's final COMB (0.0973, 0.9574) m (§6.1) is reached with straight legs (ankle 90°,
# knee 0°) and the trunk leaning 3.4° (hip flexion); the foot COM is taken at mid-link on the
# ground. See tests/test_body.py.
TABLE1_LINKS = (
    Link("foot", 0.87, 0.11, 0.055, (5.2e-4, 0.002, 0.002, 1.9e-4, -1.3e-4, 3.1e-5)),
    Link("shank", 3.48, 0.44, 0.590 * 0.44, (0.0067, 0.05, 0.05, -0.001, -0.001, 2.6e-4)),
    Link("thigh", 8.92, 0.385, 0.571 * 0.385, (0.02, 0.11, 0.11, 0.006, 0.006, 5.29e-4)),
    Link("hat", 46.17, 0.83, 0.2610, (0.64, 2.58, 2.25, -0.03, 3.8e-4, 0.002)),
)


@dataclass(frozen=True)
class BodyParameters:
    """Anthropometry of the chain foot → shank → thigh → HAT (thesis Table 1, §3.2)."""

    links: tuple[Link, Link, Link, Link] = TABLE1_LINKS
    subject_mass: float = 72.6
    """Mass of the whole subject, kg; only used to normalise torques (N m/kg). Table 1's 59.44 kg
    chain is the HAT plus one leg of this subject (DESIGN.md §2)."""
    gravity: float = 9.81
    """Magnitude of gravity, m/s², acting along −y."""

    def __post_init__(self) -> None:
        if tuple(link.name for link in self.links) != LINKS:
            raise ParameterError(f"links must be named {LINKS} in that order")
        _positive("subject_mass", self.subject_mass)
        _positive("gravity", self.gravity)

    @property
    def total_mass(self) -> float:
        """Mass of all four links, kg (eq 36 counts the foot too)."""
        return sum(link.mass for link in self.links)

    def link(self, name: str) -> Link:
        return self.links[LINKS.index(name)]


@dataclass(frozen=True)
class JointLimits:
    """Rotation limits and maximum permissible cushion deformation per joint (thesis Table 5)."""

    min_deg: tuple[float, float, float]
    """Lower limit of (ankle, knee, hip), degrees."""
    max_deg: tuple[float, float, float]
    """Upper limit of (ankle, knee, hip), degrees."""
    max_deformation_deg: tuple[float, float, float]
    """Maximum permissible cushion deformation beyond either limit, degrees."""
    name: str = "limits"

    def __post_init__(self) -> None:
        _per_joint(f"{self.name}.min_deg", self.min_deg, _finite)
        _per_joint(f"{self.name}.max_deg", self.max_deg, _finite)
        _per_joint(f"{self.name}.max_deformation_deg", self.max_deformation_deg, _positive)
        for joint, lo, hi in zip(JOINTS, self.min_deg, self.max_deg):
            if not lo < hi:
                raise ParameterError(
                    f"{self.name}[{joint}]: min_deg ({lo}) must be < max_deg ({hi})")


# Table 5, model-V (physiological and motion-related constraints, Soni & Vaz 2021).
TABLE5_MODEL_V = JointLimits((78.0, -100.0, 0.0), (90.0, 0.0, 117.0), (6.0, 4.0, 8.0), "model_v.limits")
# Table 5, model-A (physiological constraints only, Roaas & Andersson 1982).
TABLE5_MODEL_A = JointLimits((50.0, -143.0, -10.0), (106.0, 0.0, 130.0), (6.0, 4.0, 8.0), "model_a.limits")


@dataclass(frozen=True)
class CushionParameters:
    """Nonlinear C2/R2 cushion of the conditional rotational coupling (eq 17-20, Table 4)."""

    stiffness: float = 5.0
    """C2, the constant multiplier of the nonlinear C element, N m (Table 4)."""
    damping: float = 20.0
    """R2, the constant multiplier of the nonlinear R element, N m s/rad (Table 4; DESIGN.md §3)."""
    tangent_from: float = 0.95
    """Fraction of the maximum deformation beyond which eq 19-20 are continued by their tangent
    (C¹), dimensionless; the solve stops with an error at 1.0 (DESIGN.md §3)."""

    def __post_init__(self) -> None:
        _non_negative("cushion.stiffness", self.stiffness)
        _non_negative("cushion.damping", self.damping)
        if not (0.0 < self.tangent_from < 1.0):
            raise ParameterError(f"cushion.tangent_from must be in (0, 1), got {self.tangent_from!r}")


@dataclass(frozen=True)
class SeatPlanParameters:
    """The CNS's planned seat-off (issue 7; not in the thesis): while seated, model-V places its
    hip height with a second PD along a planned unloading profile (:mod:`sts_pin.control.seat_plan`)."""

    enabled: bool = True
    """Plan the seat-off (used only when the seat is on); off gives the core's seat-off by drift."""
    seat_off_fraction: float = 0.15
    """Planned seat-off as a fraction of ``trajectory.duration`` after ``trajectory.start_time``,
    dimensionless (0.15 ≈ 0.97 s, where the default path left the seat before the plan existed)."""
    unloading_duration: float = 0.4
    """Time over which the planned seat load falls from its t0 share to 0, ending at seat-off, s."""
    lift_speed: float = 0.1
    """Speed at which the planned hip rises after seat-off, m/s."""
    lift_ramp: float = 0.1
    """Time to reach ``lift_speed`` after seat-off (constant acceleration; C¹ target), s."""
    release_duration: float = 0.2
    """Time after seat-off over which the hip PD's gain falls smoothly from 1 to 0, s."""
    sag_compensation: float = 0.5
    """Fraction of model-A's static sag c_A (F0 − F_p) under the load the legs take over (c_A from
    the PID gains, Table 6) by which the planned hip is raised, dimensionless in [0, 1.5]; it makes
    model-A's seat force follow the plan whatever the seat's stiffness (a learned value)."""
    stiffness: float = 1e6
    """Hip PD stiffness, N/m (default: C_P of the COM PD, §6.1)."""
    damping: float = 1e5
    """Hip PD damping, N s/m (default: R_D of the COM PD, §6.1)."""

    def __post_init__(self) -> None:
        if not (isinstance(self.seat_off_fraction, (int, float)) and 0.0 < self.seat_off_fraction < 1.0):
            raise ParameterError(
                f"model_v.seat_plan.seat_off_fraction must be in (0, 1), got {self.seat_off_fraction!r}")
        for name in ("unloading_duration", "lift_ramp", "release_duration", "stiffness"):
            _positive(f"model_v.seat_plan.{name}", getattr(self, name))
        _non_negative("model_v.seat_plan.lift_speed", self.lift_speed)
        if not (isinstance(self.sag_compensation, (int, float)) and 0.0 <= self.sag_compensation <= 1.5):
            raise ParameterError(f"model_v.seat_plan.sag_compensation must be in [0, 1.5], "
                                 f"got {self.sag_compensation!r}")
        _non_negative("model_v.seat_plan.damping", self.damping)


@dataclass(frozen=True)
class ModelVParameters:
    """The virtual body (CNS) of thesis §4.6, §5.2: COM PD, learned damping, model-V limits."""

    com_stiffness: float = 1e6
    """C_P of the COM PD controller (eq 45), N/m per axis (§6.1)."""
    com_damping: float = 1e5
    """R_D of the COM PD controller (eq 45), N s/m per axis (§6.1)."""
    learned_damping: tuple[float, float, float] = (70.0, 3.0, 5.0)
    """R3 of (ankle, knee, hip), N m s/rad (eq 16, §6.1)."""
    limits: JointLimits = TABLE5_MODEL_V
    cushion: CushionParameters = CushionParameters()
    seat_plan: SeatPlanParameters = SeatPlanParameters()

    def __post_init__(self) -> None:
        _non_negative("model_v.com_stiffness", self.com_stiffness)
        _non_negative("model_v.com_damping", self.com_damping)
        _per_joint("model_v.learned_damping", self.learned_damping, _non_negative)


@dataclass(frozen=True)
class PIDGains:
    """Per-joint PID of model-A (eq 26-28, Table 6)."""

    kp: tuple[float, float, float] = (5e4, 4e4, 3e4)
    """Proportional gain C of (ankle, knee, hip), N m/rad (Table 6)."""
    kd: tuple[float, float, float] = (5e3, 4e3, 3e3)
    """Derivative gain R of (ankle, knee, hip), N m s/rad (Table 6)."""
    ki: tuple[float, float, float] = (5e3, 4e3, 3e3)
    """Integral gain Se of (ankle, knee, hip), N m/(rad s) (Table 6; DESIGN.md §3)."""

    def __post_init__(self) -> None:
        _per_joint("model_a.pid.kp", self.kp, _non_negative)
        _per_joint("model_a.pid.kd", self.kd, _non_negative)
        _per_joint("model_a.pid.ki", self.ki, _non_negative)


@dataclass(frozen=True)
class SeatParameters:
    """Unilateral compliant seat under model-A's hip joint centre (DESIGN.md §3; not in the thesis)."""

    enabled: bool = True
    stiffness: float = 2e5
    """Vertical stiffness, N/m."""
    damping: float = 2e3
    """Vertical damping, N s/m; the damper never pulls: F = max(0, k δ − c ẏ) while δ > 0."""

    def __post_init__(self) -> None:
        _positive("seat.stiffness", self.stiffness)
        _non_negative("seat.damping", self.damping)


@dataclass(frozen=True)
class ModelAParameters:
    """The actual body of thesis §4.7, §5.1, §5.3: PIDs, physiological damping, model-A limits."""

    pid: PIDGains = PIDGains()
    physiological_damping: tuple[float, float, float] = (2.0, 1.5, 3.0)
    """R of (ankle, knee, hip) acting on model-A's own joint rate, N m s/rad (§6.1; DESIGN.md §3)."""
    limits: JointLimits = TABLE5_MODEL_A
    cushion: CushionParameters = CushionParameters()
    seat: SeatParameters = SeatParameters()

    def __post_init__(self) -> None:
        _per_joint("model_a.physiological_damping", self.physiological_damping, _non_negative)


@dataclass(frozen=True)
class TrajectoryParameters:
    """Desired COMB path: a piecewise quintic per axis (DESIGN.md §3; endpoints from §6.1).

    Each axis moves rest-to-rest from its start to its end value over its own window inside the
    movement; windows are fractions of ``duration`` counted from ``start_time``.
    """

    start: tuple[float, float] = (0.3516, 0.6466)
    """COMB(t_i), seated, m (§6.1)."""
    end: tuple[float, float] = (0.0973, 0.9574)
    """COMB(t_f), standing, m (§6.1)."""
    start_time: float = 0.5
    """Movement onset, s."""
    duration: float = 3.11
    """Length of the movement, s (§6.1: 4.87 − 1.76 s)."""
    x_window: tuple[float, float] = (0.0, 0.8)
    """Fractions of ``duration`` over which x moves, dimensionless."""
    y_window: tuple[float, float] = (0.1, 1.0)
    """Fractions of ``duration`` over which y moves, dimensionless."""
    shape: str = "quintic"
    """``"quintic"``: the core's minimum-jerk quintic per axis (the path of every earlier result);
    ``"knots"``: a monotone C¹ cubic through ``x_knots``/``y_knots`` (issue 7, learned by ``sts-pin tune``)."""
    x_knots: tuple[float, ...] = ()
    """For ``shape="knots"``: progress of x from start (0) to end (1) at equally spaced times inside
    ``x_window``, dimensionless, non-decreasing in [0, 1] (empty: a smooth S)."""
    y_knots: tuple[float, ...] = ()
    """As ``x_knots``, for y inside ``y_window``."""

    def __post_init__(self) -> None:
        for name, point in (("trajectory.start", self.start), ("trajectory.end", self.end)):
            if len(point) != 2:
                raise ParameterError(f"{name} needs (x, y) in m")
            for value in point:
                _finite(name, value)
        _non_negative("trajectory.start_time", self.start_time)
        _positive("trajectory.duration", self.duration)
        for name, (a, b) in (("trajectory.x_window", self.x_window),
                             ("trajectory.y_window", self.y_window)):
            if not (0.0 <= a < b <= 1.0):
                raise ParameterError(f"{name} must satisfy 0 <= start < end <= 1, got ({a}, {b})")
        if self.shape not in ("quintic", "knots"):
            raise ParameterError(f"trajectory.shape must be 'quintic' or 'knots', got {self.shape!r}")
        for name, knots in (("trajectory.x_knots", self.x_knots), ("trajectory.y_knots", self.y_knots)):
            previous = 0.0
            for i, value in enumerate(knots):
                if not (isinstance(value, (int, float)) and previous <= value <= 1.0):
                    raise ParameterError(f"{name}[{i}] must be in [{previous:g}, 1] (progress is "
                                         f"non-decreasing from 0 to 1), got {value!r}")
                previous = value


@dataclass(frozen=True)
class InitialPosture:
    """Rule that picks the seated posture out of the one-parameter IK family (DESIGN.md §3)."""

    ankle_deg: float = 90.0
    """Seated ankle angle, degrees (default 90°: shank vertical); knee and hip follow by IK."""

    def __post_init__(self) -> None:
        _finite("initial.ankle_deg", self.ankle_deg)


@dataclass(frozen=True)
class FootParameters:
    """The real foot under the thesis's welded one: support for the centre-of-pressure check
    (DESIGN.md §2, issue 7). GTC stays the world origin (x = 0); the toe lies ahead of it (x < 0).

    Anthropometry for the thesis's subject (Table 1 gives only the 0.11 m GTC-ankle link): its
    stature is about 1.72 m (ankle to head top 0.44 + 0.385 + 0.83 m, Table 1, plus an ankle
    height of 0.039 H, Winter 2009 Table 4.1); Winter's foot length is 0.152 H = 0.262 m. The heel
    lies 0.05 m behind the ankle (the calcaneus origin of the OpenSim gait2392 foot, Delp et al.
    1990, 0.049 m for a 1.8 m subject), which puts GTC, 0.11 m ahead of the ankle, under the
    metatarsal heads and the toe tip 0.10 m ahead of GTC.
    """

    heel_behind_ankle: float = 0.05
    """Distance of the heel behind the ankle joint along +x, m."""
    length: float = 0.262
    """Heel-to-toe length of the foot, m (0.152 × stature, Winter 2009 Table 4.1)."""
    cop_margin: float = 0.01
    """The centre of pressure must stay this far inside heel and toe while the foot is loaded, m."""

    def __post_init__(self) -> None:
        _non_negative("foot.heel_behind_ankle", self.heel_behind_ankle)
        _positive("foot.length", self.length)
        _non_negative("foot.cop_margin", self.cop_margin)
        if self.length <= self.heel_behind_ankle:
            raise ParameterError(f"foot.length must be > foot.heel_behind_ankle "
                                 f"({self.heel_behind_ankle:g} m), got {self.length:g}")
        if 2.0 * self.cop_margin >= self.length:
            raise ParameterError(f"foot.cop_margin must be < half of foot.length "
                                 f"({self.length / 2:g} m), got {self.cop_margin:g}")


METHODS = ("LSODA", "BDF", "Radau", "RK45", "RK23", "DOP853")


@dataclass(frozen=True)
class SolverParameters:
    """Time span, output grid and scipy ``solve_ivp`` settings."""

    t_end: float = 4.0
    """End of the run, s (§6.1: simulations are done for 4 s)."""
    dt: float = 0.01
    """Output sampling interval, s."""
    method: str = "LSODA"
    rtol: float = 1e-6
    atol: float = 1e-6
    analytic_jacobian: bool = True

    def __post_init__(self) -> None:
        _positive("solver.t_end", self.t_end)
        _positive("solver.dt", self.dt)
        if self.dt > self.t_end:
            raise ParameterError(f"solver.dt must be <= t_end ({self.t_end}), got {self.dt}")
        if self.method not in METHODS:
            raise ParameterError(f"solver.method must be one of {', '.join(METHODS)}, got {self.method!r}")
        _positive("solver.rtol", self.rtol)
        _positive("solver.atol", self.atol)


@dataclass(frozen=True)
class SimulationConfig:
    """Everything a run depends on; ``simulate(SimulationConfig())`` is the default sit-to-stand."""

    body: BodyParameters = BodyParameters()
    model_v: ModelVParameters = ModelVParameters()
    model_a: ModelAParameters = ModelAParameters()
    trajectory: TrajectoryParameters = TrajectoryParameters()
    initial: InitialPosture = InitialPosture()
    foot: FootParameters = FootParameters()
    solver: SolverParameters = SolverParameters()
    trajectory_csv: str | None = None
    """Optional path of a user ``time,x,y`` COMB file (s, m); replaces ``trajectory`` when set."""

    def replace(self, **changes: Any) -> "SimulationConfig":
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "SimulationConfig":
        """The inverse of :meth:`to_dict` (e.g. ``summary.json["parameters"]``); validates."""
        return _from_dict(cls, data)


def _from_dict(cls, data):
    if not isinstance(data, dict):
        raise ParameterError(f"{cls.__name__}: expected a mapping, got {type(data).__name__}")
    hints = typing.get_type_hints(cls)
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = set(data) - known
    if unknown:
        raise ParameterError(f"{cls.__name__}: unknown parameter(s) {', '.join(sorted(unknown))}")
    kwargs = {}
    for name, value in data.items():
        kind = hints[name]
        if dataclasses.is_dataclass(kind):
            value = _from_dict(kind, value)
        elif name == "links":
            value = tuple(_from_dict(Link, item) for item in value)
        elif isinstance(value, list):
            value = tuple(value)
        kwargs[name] = value
    return cls(**kwargs)


def with_seat(config: SimulationConfig, enabled: bool) -> SimulationConfig:
    """A copy of ``config`` with the seat switched on or off."""
    seat = dataclasses.replace(config.model_a.seat, enabled=enabled)
    return config.replace(model_a=dataclasses.replace(config.model_a, seat=seat))
