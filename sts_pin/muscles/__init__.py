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

from ..params import ParameterError, SimulationConfig


def make_actuator(config: SimulationConfig):
    """The muscle component of ``config.muscles``, or None for ``none`` (PID torque)."""
    if config.muscles == "hill":
        p = config.model_a.muscles
        if p.tendon == "compliant":
            if p.lookahead != 0.0:
                raise ParameterError(
                    f"model_a.muscles.lookahead must be 0 with model_a.muscles.tendon = compliant "
                    f"(the anticipating rule is built for the rigid tendon), got {p.lookahead!r}: "
                    f"add --set model_a.muscles.lookahead=0")
            from .compliant import CompliantHillMuscles
            return CompliantHillMuscles(p)
        if p.lookahead > 0.0:
            from .anticipation import AnticipatingHillMuscles
            return AnticipatingHillMuscles(p)
        from .hill import HillMuscles
        return HillMuscles(p)
    if config.muscles == "alternate-hill":
        from .alternate_hill import AlternateHill
        return AlternateHill(config.model_a.alternate_hill)
    return None
