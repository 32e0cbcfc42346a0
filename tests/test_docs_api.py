"""The API reference covers every public name (docs/_api.py generates its pages).

A new public module of supportfem must get its line in ``docs/_api.py``; a new name in a
documented module's ``__all__`` is documented by that module's ``automodule :members:`` page, and
every name of ``supportfem.__all__`` must be importable from one of them (or be a plain value such
as ``__version__``, listed on the top-level page).
"""

from __future__ import annotations

import importlib.util
import inspect
import pkgutil
import sys
from pathlib import Path
from types import ModuleType

import supportfem

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _api() -> ModuleType:
    spec = importlib.util.spec_from_file_location("supportfem_docs_api", DOCS / "_api.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_every_public_module_has_a_reference_page() -> None:
    listed = {name for name, _ in _api().API_MODULES}
    public = {f"supportfem.{m.name}" for m in pkgutil.iter_modules(supportfem.__path__) if not m.name.startswith("_")}
    missing = sorted(public - listed)
    assert not missing, f"add these to API_MODULES in docs/_api.py: {missing}"


def test_every_top_level_name_is_documented_in_a_subpackage() -> None:
    api = _api()
    modules = api.documented_modules()
    homeless = []
    for name in supportfem.__all__:
        obj = getattr(supportfem, name)
        if api.home_of(name, obj, modules) is None and (inspect.isclass(obj) or callable(obj)):
            homeless.append(name)
    assert not homeless, f"not in the __all__ of any documented module: {homeless}"


def test_every_subpackage_name_exists() -> None:
    for name, module in _api().documented_modules().items():
        for member in _api().public_names(module):
            assert hasattr(module, member), f"{name}.__all__ lists {member!r}, which it does not define"


def test_generated_pages_document_every_name(tmp_path: Path) -> None:
    api = _api()
    pages = {p.name: p.read_text(encoding="utf-8") for p in api.write_pages(tmp_path)}
    top = pages["supportfem.rst"]
    for name in supportfem.__all__:
        assert f"``{name}``" in top or f":py:obj:`{name} <" in top, name
    modules = api.documented_modules()
    for name, _ in api.API_MODULES:
        text = pages[f"{name}.rst"]
        if name in api.DEPRECATED:
            assert f".. automodule:: {name}\n   :no-members:" in text
        elif name in modules:
            assert f".. automodule:: {name}\n   :members:" in text
        else:
            assert name in api.OPTIONAL and "Slot:" in text
