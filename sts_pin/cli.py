"""Command line: ``sts-pin simulate --out DIR`` (and ``plot``, ``animate``).

Errors print one line naming the parameter and what is allowed, exit with status 2, and leave
no partial output.
"""
from __future__ import annotations

import argparse
import ast
import dataclasses
import json
import sys
import time

from .params import LINKS, METHODS, MUSCLE_MODELS, BodyParameters, ParameterError, SimulationConfig, with_seat


def _parse_value(text: str):
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def apply_override(config: SimulationConfig, assignment: str) -> SimulationConfig:
    """Apply ``path=value`` to a config, e.g. ``model_a.pid.kp=(5e4,4e4,3e4)`` or
    ``body.hat.mass=50`` (links are addressed by name)."""
    if "=" not in assignment:
        raise ParameterError(f"--set expects PATH=VALUE, got {assignment!r}")
    path, text = assignment.split("=", 1)
    keys = path.strip().split(".")
    value = _parse_value(text.strip())

    def replace(obj, keys):
        key = keys[0]
        if isinstance(obj, BodyParameters) and key in LINKS and len(keys) > 1:
            links = list(obj.links)
            links[LINKS.index(key)] = replace(links[LINKS.index(key)], keys[1:])
            return dataclasses.replace(obj, links=tuple(links))
        if not dataclasses.is_dataclass(obj) or key not in {f.name for f in dataclasses.fields(obj)}:
            raise ParameterError(f"--set {path}: unknown parameter {key!r}")
        if len(keys) == 1:
            old = getattr(obj, key)
            new = tuple(value) if isinstance(old, tuple) and isinstance(value, (list, tuple)) else value
            if isinstance(old, float) and isinstance(new, int) and not isinstance(new, bool):
                new = float(new)
            return dataclasses.replace(obj, **{key: new})
        return dataclasses.replace(obj, **{key: replace(getattr(obj, key), keys[1:])})

    return replace(config, keys)


def load_config(path: str) -> SimulationConfig:
    """A config from a JSON file of parameters, or from a run's ``summary.json``."""
    try:
        with open(path) as f:
            data = json.load(f)
    except OSError as exc:
        raise ParameterError(f"--config {path}: cannot be read ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise ParameterError(f"--config {path}: not valid JSON ({exc.msg}, line {exc.lineno})") from None
    if isinstance(data, dict) and "parameters" in data:
        data = data["parameters"]
    try:
        return SimulationConfig.from_dict(data)
    except TypeError as exc:
        raise ParameterError(f"--config {path}: {exc}") from None


def config_from_args(args) -> SimulationConfig:
    config = load_config(args.config) if args.config else SimulationConfig()
    for assignment in args.set or []:
        config = apply_override(config, assignment)
    solver = config.solver
    changes = {k: v for k, v in (("method", args.method), ("rtol", args.rtol), ("atol", args.atol),
                                 ("dt", args.dt), ("t_end", args.t_end)) if v is not None}
    if args.fd_jacobian:
        changes["analytic_jacobian"] = False
    config = config.replace(solver=dataclasses.replace(solver, **changes))
    if args.no_seat:
        config = with_seat(config, False)
    if args.ankle_deg is not None:
        config = config.replace(initial=dataclasses.replace(config.initial, ankle_deg=args.ankle_deg))
    if args.trajectory:
        config = config.replace(trajectory_csv=args.trajectory)
    if getattr(args, "muscles", None):
        config = config.replace(muscles=args.muscles)
    return config


def _simulate(args) -> int:
    from .simulate import simulate

    config = config_from_args(args)
    start = time.perf_counter()
    result = simulate(config)
    out = result.write(args.out)
    s = result.summary
    peaks = s["peak_net_torque"]
    print(f"wrote {out}/ ({len(result.time)} samples, {time.perf_counter() - start:.2f} s; "
          f"solve {s['solver']['wall_seconds']:.3f} s, {s['solver']['nfev']} rhs calls)")
    for joint, p in peaks.items():
        print(f"  {joint:5s} net torque {p['min_N_m']:8.1f} .. {p['max_N_m']:7.1f} N m, "
              f"max |theta_V - theta_A| {s['max_tracking_error_deg'][joint]:.3f} deg")
    ev = s["events"]
    print(f"  seat-off {ev['seat_off']} s, end of rise {ev['end_of_rise']} s, "
          f"max |COM-A - COMB| {s['max_com_tracking_error_m'] * 1e3:.1f} mm")
    behind = s["centre_of_pressure"]["behind_heel_intervals"]
    if behind:
        spans = ", ".join(f"{a:.2f}-{b:.2f} s" for a, b in behind)
        print(f"  WARNING: centre of pressure behind the heel during {spans} "
              f"(max x = {s['centre_of_pressure']['max_cop_x_m']:.3f} m); a real foot would tip")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sts-pin", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("simulate", help="run a sit-to-stand and write CSVs, summary.json, .mot/.sto")
    sim.add_argument("--out", required=True, help="output folder")
    sim.add_argument("--no-seat", action="store_true", help="the thesis's seat-less model")
    sim.add_argument("--method", choices=METHODS, default=None, help="scipy solve_ivp method (default LSODA)")
    sim.add_argument("--rtol", type=float, default=None, help="relative tolerance (default 1e-6)")
    sim.add_argument("--atol", type=float, default=None, help="absolute tolerance (default 1e-6)")
    sim.add_argument("--dt", type=float, default=None, help="output sampling interval, s (default 0.01)")
    sim.add_argument("--t-end", type=float, default=None, help="end time, s (default 4)")
    sim.add_argument("--fd-jacobian", action="store_true", help="let scipy difference the Jacobian")
    sim.add_argument("--trajectory", metavar="CSV", help="COMB from a time,x,y file (s, m)")
    sim.add_argument("--ankle-deg", type=float, default=None,
                     help="seated ankle angle that picks the initial posture (default 90)")
    sim.add_argument("--config", metavar="JSON",
                     help="start from these parameters (a JSON file, or a run's summary.json to repeat it)")
    sim.add_argument("--set", action="append", metavar="PATH=VALUE",
                     help="override any parameter, e.g. model_a.pid.kp='(5e4,4e4,3e4)' or body.hat.mass=50")
    sim.add_argument("--muscles", choices=MUSCLE_MODELS, default=None,
                     help="what turns the PID torque into joint torque (default none: the PID torque)")
    sim.set_defaults(func=_simulate)
    try:
        from .viz.cli import register
    except ImportError:  # pragma: no cover - viz is part of the package
        register = None
    if register is not None:
        register(sub)
    from .compare import register as register_compare
    register_compare(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    from .simulate import SimulationError

    try:
        return args.func(args)
    except (ParameterError, SimulationError) as exc:
        print(f"sts-pin: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
