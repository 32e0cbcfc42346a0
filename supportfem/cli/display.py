"""The ``supportfem report`` and ``supportfem explore`` subcommands (registered by :mod:`supportfem.cli`).

Only argparse runs at registration; plotly and dash are imported when a subcommand runs.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

__all__ = ["register"]


def _report(args: argparse.Namespace) -> int:
    from ..report import write_report

    t0 = time.perf_counter()
    path = write_report(args.dir, args.out, fabric=args.fabric, n_trajectories=args.trajectories)
    size = path.stat().st_size
    print(f"wrote {path} ({size / 1e6:.1f} MB, self-contained; open it in any browser) "
          f"in {time.perf_counter() - t0:.1f} s")
    return 0


def _explore(args: argparse.Namespace) -> int:
    from ..report.explore import serve

    if not 0 < args.port < 65536:
        from ..errors import InvalidInputError

        raise InvalidInputError(f"--port must be in 1..65535. Got {args.port}.")
    print(f"supportfem explore: http://127.0.0.1:{args.port}/ (Ctrl-C stops it)", file=sys.stderr, flush=True)
    serve(quick=args.quick, port=args.port)
    return 0


def register(sub: Any) -> None:
    """Add ``report`` and ``explore`` to the subparsers ``sub``; each sets ``args.run``."""
    r = sub.add_parser(
        "report", help="write a self-contained interactive HTML report of a study directory",
        description="Write one HTML file (plotly, its JavaScript embedded once: it opens offline) with the study's "
                    "tables, 3-D views of the belts on the body coloured by pressure, the flat patterns with zones, "
                    "elastic level and force transfer trajectories; motion and optimizer results get their own "
                    "sections. Needs: pip install supportfem[report].")
    r.add_argument("dir", metavar="DIR", help="a study directory (e.g. written by supportfem compare)")
    r.add_argument("--out", default=None, metavar="FILE", help="the HTML file (default DIR/report.html)")
    r.add_argument("--fabric", default=None,
                   help="fabric of the belts, for the tension trajectories (default: the one recorded in DIR)")
    r.add_argument("--trajectories", type=int, default=3, metavar="N", help="trajectories per belt (default 3)")
    r.set_defaults(run=_report)
    e = sub.add_parser(
        "explore", help="a design explorer in the browser (served on 127.0.0.1)",
        description="Serve a local design explorer (Dash) on 127.0.0.1: choose fabric, scheme, pre-stretch, dip "
                    "angle, widths, placement and posture, solve, and compare with the previous design. Results "
                    "are cached by their settings. Needs: pip install supportfem[report].")
    e.add_argument("--quick", action="store_true",
                   help="coarse meshes (2.5 cm belt, 1 cm torso): a solve takes about 10-30 s")
    e.add_argument("--port", type=int, default=8050, help="port on 127.0.0.1 (default 8050)")
    e.set_defaults(run=_explore)
