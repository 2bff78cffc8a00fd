"""One run end to end: :func:`build` (system and static start), :func:`solve`, :func:`label`."""
from __future__ import annotations

from .build import InitialState, build
from .params import SimulationConfig
from .results import Result, label
from .solve import SimulationError, output_grid, solve

__all__ = ["InitialState", "SimulationError", "build", "output_grid", "simulate", "solve"]


def simulate(config: SimulationConfig | None = None) -> Result:
    """Run one sit-to-stand and return its labelled :class:`~sts_pin.results.Result`."""
    config = config or SimulationConfig()
    system, init = build(config)
    sol, stats = solve(system, init.x, config)
    result = label(system, init, sol, stats, config)
    if config.assist.kind != "none":  # the same run without the device, for the comparison
        from .params import AssistParameters
        from .summary import assist_summary

        baseline = simulate(config.replace(assist=AssistParameters()))
        result.baseline_subject = baseline.tau_subject
        result.summary["assist"] = assist_summary(result.summary, baseline.summary, config.assist)
        if config.assist.kind == "profile":
            result.summary["parameters"]["assist"]["profile_csv_sha256"] = system["assist"].sha256
    return result
