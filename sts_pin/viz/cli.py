"""``sts-pin plot DIR`` and ``sts-pin animate DIR [--html FILE]`` (registered by sts_pin.cli).

matplotlib and meshcat are imported inside the handlers only.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _load(prog: str, directory: str):
    """The tables of an output folder, or None after printing one error line."""
    from ..tables import load_tables
    try:
        return load_tables(directory)
    except (FileNotFoundError, ValueError, OSError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return None


def _plot(args: argparse.Namespace) -> int:
    tables = _load("sts-pin plot", args.dir)
    if tables is None:
        return 2
    from .plots import plot_all
    out = Path(args.out) if args.out else Path(args.dir) / "figures"
    try:
        paths = plot_all(tables, out, dpi=args.dpi, n_postures=args.postures)
    except (KeyError, ValueError) as exc:
        print(f"sts-pin plot: error: {args.dir}: cannot plot ({exc!r})", file=sys.stderr)
        return 2
    print(f"wrote {len(paths)} files to {out}")
    return 0


def _animate(args: argparse.Namespace) -> int:
    tables = _load("sts-pin animate", args.dir)
    if tables is None:
        return 2
    if not args.speed > 0:
        print(f"sts-pin animate: error: --speed must be > 0, got {args.speed}", file=sys.stderr)
        return 2
    from .meshcat_viz import animate
    progress = False if args.no_progress else None
    try:
        if args.html:
            path = animate(tables, html=args.html, speed=args.speed, progress=progress,
                           repetitions=args.repetitions)
            print(f"wrote {path}")
            return 0
        animate(tables, wait=True, open_browser=args.open, speed=args.speed,
                repetitions=args.repetitions, zmq_url=args.zmq_url, progress=progress)
    except (KeyError, ValueError) as exc:
        print(f"sts-pin animate: error: {args.dir}: cannot animate ({exc!r})", file=sys.stderr)
        return 2
    return 0


def register(subparsers) -> None:
    """Add the ``plot`` and ``animate`` subcommands to ``subparsers`` (from ``add_subparsers``)."""
    p = subparsers.add_parser(
        "plot", help="write figures (PNG and SVG) of an output folder into DIR/figures",
        description="Write the figures of a run (joint angles and torques as thesis Figures "
                    "16-18, posture strip as Figure 15, COM paths, seat/ground forces) as PNG "
                    "and SVG into DIR/figures.")
    p.add_argument("dir", metavar="DIR", help="output folder of `sts-pin simulate --out DIR`")
    p.add_argument("--out", metavar="FIGDIR", help="write the figures here instead (default DIR/figures)")
    p.add_argument("--dpi", type=int, default=120, help="PNG resolution (default 120)")
    p.add_argument("--postures", type=int, default=8, help="stick figures in the posture strip (default 8)")
    p.set_defaults(func=_plot)

    a = subparsers.add_parser(
        "animate", help="play an output folder in the browser (meshcat), or write a static HTML file",
        description="Start a meshcat server, print its URL and play the motion of model-A (solid) "
                    "and model-V (ghost) with the COM markers, seat, ground and ground-reaction "
                    "arrow; Ctrl-C stops the server. With --html FILE, write a self-contained "
                    "HTML file that plays offline, and exit.")
    a.add_argument("dir", metavar="DIR", help="output folder of `sts-pin simulate --out DIR`")
    a.add_argument("--html", metavar="FILE", help="write a static HTML animation to FILE and exit")
    a.add_argument("--open", action="store_true", help="open the URL in the default web browser")
    a.add_argument("--speed", type=float, default=1.0, help="playback speed factor (default 1)")
    a.add_argument("--repetitions", type=int, default=1, help="times to play the motion (default 1)")
    a.add_argument("--zmq-url", metavar="URL", help="use a running meshcat-server instead of starting one")
    a.add_argument("--no-progress", action="store_true", help="no progress bar")
    a.set_defaults(func=_animate)
