"""The display layer: a self-contained HTML study report and a design explorer (``pip install supportfem[report]``).

* :func:`write_report` — one offline HTML file per study directory (plotly, its JavaScript
  embedded once): interactive 3-D views of the posed body with the worn belts coloured by
  pressure, the flat patterns with zones, elastic level and force-transfer trajectories, the
  schemes side by side on one colour scale, the summary tables; motion and optimizer studies
  get their own sections when their files are present (:mod:`supportfem.report.sections`).
* :mod:`supportfem.report.explore` — ``supportfem explore``: a local Dash app to change a
  design, solve and compare.

The core package never imports this subpackage; plotly and dash are imported on first use.
"""

from __future__ import annotations

import html
import time
from pathlib import Path
from typing import Any

from .._validation import check_int, fail
from .._version import __version__
from ..journal import atomic_write
from .sections import SECTION_BUILDERS, ReportContext, Section, html_table, journal_settings

__all__ = ["SECTION_BUILDERS", "ReportContext", "Section", "html_table", "write_report"]

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;margin:0 auto;max-width:1250px;padding:0 18px;
color:#222}
h1{font-size:1.6em;margin-top:1em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}
table{border-collapse:collapse;margin:.6em 0;font-size:.9em}th,td{border:1px solid #ccc;padding:3px 8px}
th{background:#f3f3f3}td{text-align:right}td:first-child,td:nth-child(2){text-align:left}
nav a{margin-right:1em}.note{color:#8a5a00}.meta{color:#666;font-size:.85em}
"""


def _figure_html(fig: Any, first: bool, n: int) -> str:
    return str(fig.to_html(full_html=False, include_plotlyjs=bool(first), div_id=f"figure-{n}",
                           config={"displaylogo": False, "responsive": True}))


def write_report(
    study_dir: str | Path, path: str | Path | None = None, *, fabric: Any = None, n_trajectories: int = 3,
) -> Path:
    """Write the HTML report of a study directory; returns the path written.

    Parameters
    ----------
    study_dir
        A directory written by ``supportfem compare`` (and/or a motion or optimizer run).
    path
        The HTML file (default ``<study_dir>/report.html``), written atomically.
    fabric
        The fabric (a :class:`~supportfem.materials.fabric.Fabric` or a library name) for the
        tension trajectories; default: the one recorded in the directory's journal, if any (else
        the report says the trajectories are left out).
    n_trajectories
        Trajectories per belt.

    Returns
    -------
    pathlib.Path
        The file: self-contained (plotly.js embedded once), it opens offline in any browser.
    """
    from ._deps import plotly

    d = Path(study_dir)
    if not d.is_dir():
        raise fail("study_dir", "an existing study directory", str(study_dir))
    out = d / "report.html" if path is None else Path(path)
    pl = plotly()
    t0 = time.perf_counter()
    ctx = ReportContext(fabric=fabric, n_trajectories=check_int(n_trajectories, "n_trajectories", low=0),
                        settings=journal_settings(d))
    sections: list[Section] = []
    for _, build in SECTION_BUILDERS:
        sections += build(d, ctx)
    if not sections:
        raise fail("study_dir", "a directory with study results (comparison.csv, a per-frame motion CSV or an "
                                "optimizer evaluation log)", str(study_dir))
    title = f"supportfem report — {d.resolve().name}"
    body: list[str] = [f"<h1>{html.escape(title)}</h1>"]
    meta = f"supportfem {__version__}, plotly {pl.version}; written {time.strftime('%Y-%m-%d %H:%M:%S')}"
    body.append(f'<p class="meta">{html.escape(meta)}</p>')
    if ctx.settings:
        rows = [{"setting": k, "value": v if not isinstance(v, (dict, list)) else str(v)}
                for k, v in ctx.settings.items()]
        body.append(html_table(rows, [("setting", "setting"), ("value", "value")], css="settings"))
    body.append("<nav>" + "".join(f'<a href="#{s.anchor}">{html.escape(s.title)}</a>' for s in sections) + "</nav>")
    body += [f'<p class="note">{html.escape(n)}</p>' for n in ctx.notes]
    n_fig = 0
    for s in sections:
        body.append(f'<section id="{html.escape(s.anchor)}"><h2>{html.escape(s.title)}</h2>')
        for part in s.parts:
            if isinstance(part, str):
                body.append(part)
            else:
                body.append(_figure_html(part, n_fig == 0, n_fig))
                n_fig += 1
        body.append("</section>")
    body.append(f'<p class="meta">built in {time.perf_counter() - t0:.1f} s</p>')
    page = (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
            f"<style>{_CSS}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(out, "w") as fh:
        fh.write(page)
    return out
