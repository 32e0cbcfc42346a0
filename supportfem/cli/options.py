"""The options and settings the ``supportfem`` subcommands share: body and belt options, the discretisation,
the torso and the reference designs they build, and the bad-input exception the commands turn into exit code 2."""

from __future__ import annotations

import argparse
import math
from typing import Any

QUICK = {"element_size": 0.025, "resolution": 0.01}
"""The ``--quick`` setting: belt elements of 2.5 cm on a torso meshed at 1 cm (CI, smoke tests)."""

_DEFAULT = {"element_size": 0.015, "resolution": 0.005}
"""The default setting: belt elements of 1.5 cm on a torso meshed at 5 mm, the coarsest whose metrics (means over
the 16 solves) lie within 2.5 % of those at 1.25 cm / 2.5 mm (see docs/comparison.md, "Mesh convergence")."""
_POSTURES = ("standing", "walking", "turning", "sitting")
_SCHEMES = ("uniform", "front_enhanced", "three_zone", "gradient")


def _body_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("body and belt")
    g.add_argument("--week", type=float, default=30.0, metavar="W",
                   help="gestational week of the parametric torso, in [20, 40] (default 30)")
    g.add_argument("--height", type=float, default=1.63, metavar="H",
                   help="stature [m], in [1.50, 1.80] (default 1.63)")
    g.add_argument("--mass", type=float, default=65.0, metavar="M", help="body mass [kg], in [45, 95] (default 65)")
    g.add_argument("--fabric", default="power_net",
                   help="base fabric from the library (power_net, warp_knit_tricot, single_jersey_elastane, "
                        "cotton_elastane_rib, spacer_fabric; default power_net)")
    g.add_argument("--prestretch", type=float, default=0.15, metavar="E",
                   help="hoop pre-strain set by the closure at the belt line (default 0.15)")
    g.add_argument("--friction", type=float, default=None, metavar="MU",
                   help="belt-skin Coulomb friction coefficient (default: the fabric's)")
    s = p.add_argument_group("discretisation")
    s.add_argument("--quick", action="store_true",
                   help=f"coarse setting for CI and smoke tests (element size {QUICK['element_size']} m, "
                        f"torso resolution {QUICK['resolution']} m); explicit options still win")
    s.add_argument("--element-size", type=float, default=None, metavar="H",
                   help=f"belt element size [m] (default {_DEFAULT['element_size']}, quick {QUICK['element_size']})")
    s.add_argument("--resolution", type=float, default=None, metavar="R",
                   help=f"torso mesh resolution [m] (default {_DEFAULT['resolution']}, quick {QUICK['resolution']})")


class _BadInput(Exception):
    pass


def _settings(args: argparse.Namespace) -> dict[str, float]:
    base = QUICK if args.quick else _DEFAULT
    h = base["element_size"] if args.element_size is None else args.element_size
    res = base["resolution"] if args.resolution is None else args.resolution
    for name, val in (("--element-size", h), ("--resolution", res), ("--prestretch", args.prestretch)):
        if not math.isfinite(val) or val < 0 or (val == 0 and name != "--prestretch"):
            raise _BadInput(f"{name} must be a positive number. Got {val:g}.")
    if args.friction is not None and (not math.isfinite(args.friction) or args.friction < 0):
        raise _BadInput(f"--friction must be a non-negative number. Got {args.friction:g}.")
    return {"element_size": h, "resolution": res}


def _check_fabric(args: argparse.Namespace) -> None:
    from ..materials.library import FABRICS

    if args.fabric not in FABRICS:
        raise _BadInput(f"--fabric must be one of {', '.join(FABRICS)}. Got {args.fabric!r}.")


def _torso_and_designs(args: argparse.Namespace, res: float) -> tuple[Any, dict[str, Any]]:
    from ..bodies.torso import PregnantTorso
    from ..study.compare import default_designs

    _check_fabric(args)
    torso = PregnantTorso(args.week, args.height, args.mass, resolution=res)
    return torso, default_designs(torso, fabric=args.fabric, prestretch=args.prestretch)
