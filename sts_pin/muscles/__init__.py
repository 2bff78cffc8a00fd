"""Muscles between model-A's PID and its joints (thesis §3.3, §4.2; DESIGN.md §3).

- ``alternate-hill``: the thesis's alternate Hill model (eq 5-12, Table 2), one series actuator
  per joint, with Golgi tendon organ and spindle signals (:mod:`.alternate_hill`);
- ``hill``: nine De Groote 2016 musculotendons of OpenSim Moco's squat-to-stand leg with rigid
  (:mod:`.hill`) or compliant (:mod:`.compliant`) tendons (:mod:`.curves`, :mod:`.geometry`,
  :mod:`.allocation`); outputs in :mod:`.records`.

:func:`make_actuator` builds the component of a run (None for ``none``). The simulator never
imports OpenSim; the geometry comes from ``sts_pin/data``.
"""
from __future__ import annotations

from ..params import SimulationConfig


def make_actuator(config: SimulationConfig):
    """The muscle component of ``config.muscles``, or None for ``none`` (PID torque)."""
    if config.muscles == "hill":
        if config.model_a.muscles.tendon == "compliant":
            from .compliant import CompliantHillMuscles
            return CompliantHillMuscles(config.model_a.muscles)
        from .hill import HillMuscles
        return HillMuscles(config.model_a.muscles)
    if config.muscles == "alternate-hill":
        from .alternate_hill import AlternateHill
        return AlternateHill(config.model_a.alternate_hill)
    return None
