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
    return label(system, init, sol, stats, config)
