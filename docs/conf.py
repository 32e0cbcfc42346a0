"""Sphinx configuration of the supportfem documentation.

Build: ``python -m sphinx -W -b html docs docs/_build/html`` (the ``docs`` extra installs what it needs).
Markdown pages are read by MyST, docstrings (numpy style) by numpydoc, and every script of
``examples/`` is executed by sphinx-gallery into ``docs/auto_examples/``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(HERE))

from _api import write_pages  # noqa: E402

import supportfem  # noqa: E402

project = "supportfem"
author = "supportfem developers"
copyright = "supportfem developers"
release = supportfem.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = [
    "_build", "verification_results.md", "guide/_*.md", "Thumbs.db", ".DS_Store",
    "auto_examples/*.ipynb", "auto_examples/*.py", "auto_examples/*.zip", "auto_examples/*.json",
    "auto_examples/*.md5",
]
templates_path: list[str] = []

# --- MyST: $…$ / $$…$$ maths, anchors for the headings, ``{include}`` of generated pages
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
suppress_warnings = ["myst.header", "config.cache"]

# --- autodoc + numpydoc
autodoc_member_order = "bysource"
autodoc_inherit_docstrings = False  # e.g. Executor.submit's docstring is not numpy style
autodoc_typehints = "none"          # the numpy-style docstrings state types and units themselves
autodoc_default_options = {"exclude-members": "__init__, __new__, __post_init__"}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks: set[str] = set()
numpydoc_xref_param_type = False

# --- sphinx-gallery: every script of examples/ is a gallery example
QUICK = os.environ.get("SUPPORTFEM_DOCS_QUICK", "1") != "0"


_SCRAPED: dict[str, set[int]] = {}


def _unmanaged_figures(block: Any, block_vars: dict[str, Any], gallery_conf: dict[str, Any]) -> str:
    """Scrape matplotlib ``Figure`` objects made without pyplot (``supportfem.plot`` returns them).

    They are found in the example's globals (directly, or in a list/dict/tuple value) and saved
    once each. This scraper runs before sphinx-gallery's matplotlib scraper: a figure pyplot
    still manages is left to it (and remembered, so that it is not taken again once closed).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from sphinx_gallery.scrapers import figure_rst

    seen = _SCRAPED.setdefault(str(block_vars.get("src_file", "")), set())
    found: list[Figure] = []

    def visit(value: Any, depth: int = 0) -> None:
        if isinstance(value, Figure):
            if id(value) in seen:
                return
            seen.add(id(value))
            if getattr(value.canvas, "manager", None) is None:
                found.append(value)
        elif depth < 2 and isinstance(value, dict):
            for item in value.values():
                visit(item, depth + 1)
        elif depth < 2 and isinstance(value, (list, tuple)):
            for item in value:
                visit(item, depth + 1)

    for value in list(block_vars["example_globals"].values()):
        visit(value)
    paths = []
    for fig, path in zip(found, block_vars["image_path_iterator"], strict=False):
        FigureCanvasAgg(fig)
        fig.savefig(path, dpi=100)
        paths.append(path)
    return figure_rst(paths, gallery_conf["src_dir"])


sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": str(HERE / "auto_examples"),
    "filename_pattern": r"\.py$",          # every script is executed
    "ignore_pattern": r"[\\/]_[^\\/]*\.py$",   # private helpers (_name.py) are not examples
    "image_scrapers": (_unmanaged_figures, "matplotlib"),
    "download_all_examples": False,
    "plot_gallery": os.environ.get("SUPPORTFEM_DOCS_GALLERY", "1") != "0",
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "abort_on_example_error": True,
    "reset_modules": ("matplotlib",),
    "capture_repr": (),
    "show_memory": False,
    "show_signature": False,
    "line_numbers": False,
    "min_reported_time": 1,
}

# --- HTML
try:
    import pydata_sphinx_theme  # noqa: F401

    html_theme = "pydata_sphinx_theme"
    html_theme_options = {
        "navigation_depth": 2,
        "show_toc_level": 2,
    }
except ImportError:  # pragma: no cover - the default theme
    html_theme = "alabaster"
html_title = f"supportfem {release}"
html_static_path: list[str] = []
html_show_sourcelink = False


#: pages other parts of the release add (written with their code); linked when present
ADDON_PAGES = [
    ("motion", "Motion", "``supportfem.solve_motion``: the belt worn through a posture sequence (walking, "
     "turning, sit-to-stand, a five-phase day), frame by frame with the friction history carried along; the "
     "per-frame support force (eq. 12), pressure gradient (eq. 13), frame comfort (eq. 14) and sequence comfort "
     "(eq. 15); the CLI ``supportfem motion``; gallery: the support over time."),
    ("optimize", "Optimization", "``supportfem.optimize``: a Latin-hypercube start, a Gaussian process of the "
     "design score (eq. 8) and an upper-confidence-bound search (eq. 10) within the manufacturing limits "
     "(eq. 9), in the ``opt`` extra; the CLI ``supportfem optimize``; gallery: the convergence curve."),
    ("population", "Populations", "designs over a sampled population of bodies."),
    ("report", "Reports", "reports of a study."),
]


def _write_addon_links() -> None:
    lines = []
    for stem, title, text in ADDON_PAGES:
        if (HERE / f"{stem}.md").exists():
            lines.append(f"* [**{title}**](../{stem}.md) — {text}")
        else:
            lines.append(f"* **{title}** (`docs/{stem}.md`, not part of this build) — {text}")
    (HERE / "guide" / "_addons.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    present = [f"/{stem}" for stem, _, _ in ADDON_PAGES if (HERE / f"{stem}.md").exists()]
    toc = ["```{toctree}", ":maxdepth: 1", ":hidden:", ":caption: Add-on pages", "", *present, "```"] if present else []
    (HERE / "guide" / "_addons_toc.md").write_text("\n".join(toc) + "\n", encoding="utf-8")


def _generate_api(app: Any) -> None:
    write_pages(HERE / "api" / "generated")
    _write_addon_links()


def setup(app: Any) -> None:
    app.connect("builder-inited", _generate_api, priority=100)
