"""The API reference's module list and the stub pages generated from it at build time.

One line of :data:`API_MODULES` per documented (sub)package: ``docs/conf.py`` writes one page per
entry into ``docs/api/generated/`` (``automodule`` with ``:members:``, which follows the module's
``__all__``), a page of the top-level names pointing at where each one is documented, and, for an
optional module that is not importable on this branch, a one-line placeholder page.
``tests/test_docs_api.py`` checks that every public name is covered.
"""

from __future__ import annotations

import importlib
import importlib.util
from pathlib import Path
from types import ModuleType

#: (module, one-line description); the order is the reading order of the reference.
API_MODULES: list[tuple[str, str]] = [
    ("supportfem.materials", "Tensile curves, compression-free membrane laws, contact and tissue laws, fabrics"),
    ("supportfem.bodies", "Analytic and triangulated bodies, the pregnant torso, postures, scans, populations"),
    ("supportfem.design", "Belt patterns and meshes, zones, placement, designs, reference schemes, manufacturing limits"),
    ("supportfem.solver", "The membrane–contact Newton solver"),
    ("supportfem.metrics", "Pressure, support and comfort metrics"),
    ("supportfem.study", "Comparing designs over bodies and postures: tasks, executors, journals"),
    ("supportfem.io", "Result tables, VTU meshes, and the readers and writers of scans and tensile records"),
    ("supportfem.query", "The closest-point query engine of triangle meshes"),
    ("supportfem.journal", "Run journals keyed by their settings"),
    ("supportfem.plot", "Pressure maps (matplotlib, the plot extra)"),
    ("supportfem.errors", "The exception and warning hierarchy"),
    ("supportfem.cli", "The command-line interface"),
    ("supportfem.motion", "Belt motion through posture sequences"),
    ("supportfem.optimize", "Surrogate search of belt designs (the opt extra)"),
    ("supportfem.trajectories", "Force transfer trajectories: field lines of the major membrane tension"),
    ("supportfem.report", "The display layer: HTML study reports and the design explorer (the report extra)"),
    ("supportfem.geometry", "Deprecated: the 0.1 package, its names re-exported from bodies and design"),
]

#: optional modules that may be absent on a branch: a placeholder page is written instead.
OPTIONAL = {"supportfem.optimize", "supportfem.report"}

#: deprecated modules: their page is the module docstring only, and no name is documented there.
DEPRECATED = {"supportfem.geometry"}

#: modules whose classes are documented with the members of their bases (``TriangulatedBody`` keeps its
#: mesh geometry and its queries in base classes of their own private modules).
INHERITED_MEMBERS = {"supportfem.bodies"}


def importable(name: str) -> ModuleType | None:
    """The module if it exists and imports, else ``None``."""
    try:
        if importlib.util.find_spec(name) is None:
            return None
        return importlib.import_module(name)
    except ImportError:
        return None


def public_names(module: ModuleType) -> list[str]:
    """The module's ``__all__`` (or its public non-module attributes when it has none)."""
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")]
    return list(names)


def documented_modules() -> dict[str, ModuleType]:
    """The importable modules of :data:`API_MODULES` (without the :data:`DEPRECATED` ones)."""
    out = {}
    for name, _ in API_MODULES:
        if name in DEPRECATED:
            continue
        module = importable(name)
        if module is not None:
            out[name] = module
    return out


def home_of(obj_name: str, obj: object, modules: dict[str, ModuleType]) -> str | None:
    """The documented module whose ``__all__`` holds ``obj_name`` bound to the same object."""
    for mod_name, module in modules.items():
        if obj_name in public_names(module) and getattr(module, obj_name, None) is obj:
            return mod_name
    return None


def _title(text: str) -> str:
    return f"{text}\n{'=' * len(text)}\n"


def write_pages(out_dir: Path) -> list[Path]:
    """Write the generated API pages into ``out_dir``; returns the paths written."""
    import supportfem

    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    modules = documented_modules()
    lines = [_title("supportfem (top level)"),
             ".. automodule:: supportfem\n   :no-members:\n   :no-index:\n",
             "The names importable as ``supportfem.<name>``; each is documented in its subpackage.\n",
             ".. list-table::\n   :header-rows: 1\n   :widths: 30 70\n\n   * - name\n     - documented in\n"]
    for name in supportfem.__all__:
        obj = getattr(supportfem, name)
        home = home_of(name, obj, modules)
        target = f":py:obj:`{name} <{home}.{name}>`" if home else f"``{name}``"
        lines.append(f"   * - {target}\n     - ``{home or 'supportfem'}``\n")
    path = out_dir / "supportfem.rst"
    path.write_text("\n".join(lines), encoding="utf-8")
    written.append(path)
    for name, description in API_MODULES:
        path = out_dir / f"{name}.rst"
        if name in DEPRECATED:
            body = f"{_title(f'{name} — {description}')}\n.. automodule:: {name}\n   :no-members:\n"
        elif name in modules:
            inherited = "   :inherited-members:\n" if name in INHERITED_MEMBERS else ""
            body = (f"{_title(f'{name} — {description}')}\n"
                    f".. automodule:: {name}\n   :members:\n   :show-inheritance:\n{inherited}")
        elif name in OPTIONAL:
            body = (f"{_title(f'{name} — {description}')}\n"
                    f"*Slot:* ``{name}`` is not part of this build (it is merged in this release); "
                    "this page documents it once it is importable.\n")
        else:
            raise ImportError(f"{name} is listed in docs/_api.py but cannot be imported")
        path.write_text(body, encoding="utf-8")
        written.append(path)
    return written
