"""sts_pin: sit-to-stand simulation after the thesis in ``shared/seed`` (see README).

>>> import sts_pin
>>> result = sts_pin.simulate()                    # default: seat on, LSODA, 4 s
>>> result.tables().angles["knee_A"][-1]           # final knee angle, deg

The names below are imported on first use, so ``sts-pin plot`` and ``animate`` do not pay for
scipy's solvers and optimisers.
"""
from importlib import import_module

_EXPORTS = {"SimulationConfig": "params", "ParameterError": "params", "with_seat": "params",
            "Result": "results", "SimulationError": "solve", "simulate": "simulate",
            "build": "build", "Tables": "tables", "load_tables": "tables"}
__all__ = list(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        value = getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    try:  # a submodule, as ``sts_pin.body`` after ``import sts_pin``
        return import_module(f".{name}", __name__)
    except ModuleNotFoundError:
        raise AttributeError(f"module 'sts_pin' has no attribute {name!r}") from None


def __dir__():
    return sorted(list(globals()) + __all__)
