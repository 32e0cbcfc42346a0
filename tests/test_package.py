"""Package-level contracts: public names, no side effects on import, typed marker."""

from __future__ import annotations

import importlib
import subprocess
import sys
from pathlib import Path

import supportfem as sf


def test_every_public_name_exists() -> None:
    for name in sf.__all__:
        assert hasattr(sf, name), name
    for mod in ("materials", "query", "bodies", "design", "solver", "metrics", "study", "io"):
        m = importlib.import_module(f"supportfem.{mod}")
        for name in m.__all__:
            assert hasattr(m, name), f"{mod}.{name}"


def test_geometry_of_0_1_still_resolves_with_a_deprecation_warning() -> None:
    import warnings

    import supportfem.geometry as old

    for name in old.__all__:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            obj = getattr(old, name)
        new_home = "supportfem.design" if name in {"Band", "BeltPattern", "PatternMesh", "Placement",
                                                   "pattern_length_for"} else "supportfem.bodies"
        assert obj is getattr(importlib.import_module(new_home), name)
        assert [w.category for w in caught] == [DeprecationWarning], name
        assert f"{new_home}.{name}" in str(caught[0].message)
    try:
        old.no_such_name
    except AttributeError as exc:
        assert "no_such_name" in str(exc)
    else:  # pragma: no cover
        raise AssertionError("an unknown name must raise AttributeError")


def test_import_is_quiet_and_light() -> None:
    code = (
        "import sys, warnings; warnings.simplefilter('error'); import supportfem;"
        "bad=[m for m in sys.modules if m.split('.')[0] in ('matplotlib','sklearn')]; print(bad)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
    assert out.stderr == ""


def test_py_typed_is_shipped() -> None:
    assert (Path(sf.__file__).parent / "py.typed").exists()


def test_errors_derive_from_builtins() -> None:
    assert issubclass(sf.InvalidInputError, ValueError)
    assert issubclass(sf.ConvergenceError, RuntimeError)
    assert issubclass(sf.MeshReadError, OSError)
    assert issubclass(sf.MissingDependencyError, ImportError)


def test_cli_figures_leave_matplotlib_global_state_alone(tmp_path: Path) -> None:
    # the motion figure of ``supportfem motion`` is drawn on a Figure of its own: pyplot is never
    # imported and the backend a host program chose is kept
    code = (
        "import sys, types, numpy as np, matplotlib; matplotlib.use('svg');"
        "from supportfem.cli.motion import _figure;"
        "t = np.linspace(0.0, 1.0, 5);"
        "r = types.SimpleNamespace(times=t, phases=['a', 'a', 'b', 'b', 'b'],"
        " metrics={'support_force_N': t + 1.0, 'peak_pressure_kPa': 2.0 * t});"
        f"_figure({{'uniform': r}}, __import__('pathlib').Path({str(tmp_path / 'f.png')!r}));"
        "print(matplotlib.get_backend(), 'matplotlib.pyplot' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["svg", "False"]
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
