"""All of the package's compiled (numba) code, in one place (issue 11: "no numba … unless you
measure that they are needed and keep them in one place").

- :mod:`.muscles`: the nine rigid-tendon muscles' rhs and partials (docs/MUSCLES.md §Speed);
- :mod:`.chain`: the rigid chain's arithmetic between its Pinocchio calls, for the fused rhs
  (:mod:`sts_pin.fused`; benchmarks/bench_rhs_floor.py measures why).

Each kernel restates, as loops over floats, a definition that stays readable elsewhere, and the
tests hold it to that definition. ``cache=True`` everywhere: compiled on a machine's first run,
then loaded from ``__pycache__``.
"""
