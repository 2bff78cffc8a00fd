"""Pictures of a run: matplotlib figures (thesis Figures 15-18) and a meshcat browser animation.

``import sts_pin.viz`` is cheap: matplotlib, meshcat and Pinocchio are imported only when a
function that needs them is called.

- :func:`plot_all` writes PNG and SVG figures into a folder (``sts-pin plot DIR``).
- :func:`animate` plays the motion in meshcat, or writes a self-contained static HTML file
  (``sts-pin animate DIR [--html FILE]``).

Both take a :class:`~sts_pin.tables.Tables`, an object with a ``.tables()`` method (a
:class:`~sts_pin.results.Result`), or the path of an output folder of ``sts-pin simulate``.
Conventions (DESIGN.md §1): world x posterior, y up, the person faces −x; joint angles in the
thesis's relative D-H convention (ankle 90° = shank vertical, knee 0° straight and negative when
flexed, hip positive = trunk flexed forward).
"""
from __future__ import annotations

from os import PathLike
from typing import Any

import numpy as np

from ..tables import Tables

__all__ = ["animate", "plot_all", "joint_positions", "link_lengths", "body_parameters"]


def _as_tables(source: Any) -> Tables:
    """A :class:`Tables` from a ``Tables``, an object with ``.tables()`` or an output folder path."""
    if isinstance(source, Tables):
        return source
    if hasattr(source, "tables") and callable(source.tables):
        tables = source.tables()
        if not isinstance(tables, Tables):
            raise TypeError(f"{type(source).__name__}.tables() returned {type(tables).__name__}, "
                            "expected sts_pin.tables.Tables")
        return tables
    if isinstance(source, (str, PathLike)):
        from ..tables import load_tables
        return load_tables(source)
    raise TypeError(f"expected Tables, a Result (with .tables()) or an output folder, "
                    f"got {type(source).__name__}")


def _summary_get(summary: dict, *keys: str, default: Any = None) -> Any:
    """``summary[k0][k1]...`` or ``default`` when a key is missing or the value is null."""
    node: Any = summary
    for key in keys:
        if not isinstance(node, dict) or node.get(key) is None:
            return default
        node = node[key]
    return node


def run_config(tables: Tables | None = None):
    """The run's :class:`~sts_pin.params.SimulationConfig`, from ``summary["parameters"]`` (the
    one parameter tree), or the defaults when the summary has none or it does not parse."""
    from ..params import ParameterError, SimulationConfig
    spec = _summary_get(tables.summary, "parameters") if tables is not None else None
    if isinstance(spec, dict):
        try:
            return SimulationConfig.from_dict(spec)
        except ParameterError:
            pass
    return SimulationConfig()


def body_parameters(tables: Tables | None = None):
    """The run's :class:`~sts_pin.params.BodyParameters` (thesis Table 1 by default)."""
    return run_config(tables).body


def model_v_limits(tables: Tables | None = None):
    """Model-V's joint limits of the run (thesis Table 5 by default)."""
    return run_config(tables).model_v.limits


def link_lengths(body=None) -> dict[str, float]:
    """Length of each link, m (thesis Table 1 unless ``body`` is given)."""
    from ..params import BodyParameters
    body = body or BodyParameters()
    return {link.name: float(link.length) for link in body.links}


def joint_positions(tables: Tables, model: str = "A", body=None) -> dict[str, np.ndarray]:
    """Sagittal positions (N × 2 arrays of world x, y in m) of the chain's points over time.

    Keys: ``toe`` (GTC, x = 0), ``ankle``, ``knee``, ``hip``, ``head`` (the HAT's far end) and
    ``heel`` (from ``summary["foot"]["heel_x_m"]``, default 0.16 m). ``model`` is ``"A"`` or
    ``"V"``. Forward kinematics by Pinocchio (:meth:`sts_pin.body.Body.joint_points`);
    ``body`` defaults to the run's own (:func:`body_parameters`).
    """
    from ..body import Body  # forward kinematics by Pinocchio, on the viewer's own Data

    chain = Body(body or body_parameters(tables))
    q = np.radians(np.column_stack([tables.angles[f"{j}_{model}"] for j in ("ankle", "knee", "hip")]))
    points = np.array([chain.joint_points(qk) for qk in q])  # N × (ankle, knee, hip, head) × 2
    n = len(q)
    pts = {"toe": np.zeros((n, 2))}
    for i, name in enumerate(("ankle", "knee", "hip", "head")):
        pts[name] = points[:, i]
    heel_x = float(_summary_get(tables.summary, "foot", "heel_x_m", default=0.16))
    pts["heel"] = np.column_stack([np.full(n, heel_x), np.zeros(n)])
    return pts


def plot_all(source: Any, out_dir: str | PathLike | None = None, **kwargs) -> list:
    """Write every figure as PNG and SVG; see :func:`sts_pin.viz.plots.plot_all`."""
    from .plots import plot_all as _plot_all
    return _plot_all(source, out_dir, **kwargs)


def animate(source: Any, html: str | PathLike | None = None, **kwargs):
    """Play the motion in meshcat or write a static HTML file; see
    :func:`sts_pin.viz.meshcat_viz.animate`."""
    from .meshcat_viz import animate as _animate
    return _animate(source, html=html, **kwargs)

