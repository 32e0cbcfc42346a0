"""The report and the explorer in a real browser: headless Chromium (Debian's package) driven by Playwright.

Skipped with the reason when Chromium or Playwright is missing, unless ``SUPPORTFEM_REQUIRE_BROWSER=1`` (set by
``.ci/run``, which installs both): then a missing browser fails the run instead. Marked slow: the
report test runs a ``compare --quick`` study (one posture), the explorer test two quick solves.
"""

from __future__ import annotations

import io
import os
import socket
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

CHROMIUM = os.environ.get("SUPPORTFEM_CHROMIUM", "/usr/bin/chromium")
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]

if os.environ.get("SUPPORTFEM_REQUIRE_BROWSER") == "1":
    if not Path(CHROMIUM).exists():
        raise RuntimeError(f"SUPPORTFEM_REQUIRE_BROWSER=1 but there is no Chromium at {CHROMIUM}")
    import playwright.sync_api  # noqa: F401  (an ImportError here fails the run)

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not Path(CHROMIUM).exists(), reason=f"no Chromium at {CHROMIUM} (apt-get install chromium)"),
]
playwright_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed "
                                     "(pip install supportfem[browser])")
pytest.importorskip("plotly")
pytest.importorskip("dash")


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    with playwright_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


def _not_blank(png: bytes) -> tuple[float, int]:
    """Standard deviation of the grey levels and the number of distinct colours of a screenshot."""
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)
    colours = np.unique(img.reshape(-1, 3)[::7].astype(int), axis=0)
    return float(img.mean(axis=2).std()), len(colours)


def test_report_renders_in_chromium(browser: Any, tmp_path: Path) -> None:
    from supportfem.cli import main
    from supportfem.io import ComparisonTable

    out = tmp_path / "cmp"
    assert main(["compare", "--quick", "--postures", "standing", "--jobs", "1", "--no-plots", "--out", str(out)]) == 0
    assert main(["report", str(out), "--fabric", "power_net"]) == 0
    html = out / "report.html"
    summary = ComparisonTable.load(out / "comparison.csv").summary()
    peak = f"{summary[0]['peak_pressure_kPa']:.4g}"
    page = browser.new_page(viewport={"width": 1300, "height": 1000})
    page.goto(html.as_uri(), wait_until="load", timeout=300_000)
    # the 3-D view: plotly's WebGL canvas inside the first figure
    page.wait_for_selector("#figure-0 .gl-container canvas", state="attached", timeout=300_000)
    assert "supportfem report" in page.title()
    table = page.inner_text("table.summary")
    assert "uniform" in table and peak in table
    fig = page.locator("#figure-0")
    fig.scroll_into_view_if_needed()
    page.wait_for_timeout(1500)
    std, colours = _not_blank(fig.screenshot())
    assert std > 10.0 and colours > 50  # a drawn body and belt, not a blank or single-colour canvas
    page.close()


@pytest.fixture
def explorer() -> Iterator[str]:
    from werkzeug.serving import make_server

    from supportfem.report.explore import build_app

    app = build_app(quick=True)
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    srv = make_server("127.0.0.1", port, app.server, threaded=True)
    th = threading.Thread(target=srv.serve_forever, daemon=True)
    th.start()
    yield f"http://127.0.0.1:{port}/"
    srv.shutdown()
    th.join(timeout=10)


def _support(page: Any) -> tuple[str, str]:
    row = page.locator("#metrics-table tbody tr").first
    cells = row.locator("td")
    return cells.nth(1).inner_text(), cells.nth(2).inner_text()


def test_explorer_solves_and_compares(browser: Any, explorer: str) -> None:
    page = browser.new_page(viewport={"width": 1400, "height": 1100})
    page.goto(explorer, timeout=120_000)
    assert page.title() == "supportfem explorer"
    page.click("#solve")
    page.wait_for_selector("#metrics-table", timeout=600_000)
    first, prev = _support(page)
    assert prev == "–" and float(first) > 0.0
    # one control changed: a higher pre-stretch presses and lifts more
    page.fill("#prestretch", "0.25")
    page.press("#prestretch", "Enter")
    page.wait_for_timeout(500)
    page.click("#solve")
    page.wait_for_function("document.querySelector('#design-label').innerText.includes('previous')",
                           timeout=600_000)
    second, prev = _support(page)
    assert prev == first and float(second) > float(first)
    assert "pre-stretch 0.25" in page.inner_text("#design-label")
    page.wait_for_selector("#body-map .gl-container canvas", state="attached", timeout=120_000)
    # back to the first design: served from the cache
    page.fill("#prestretch", "0.15")
    page.press("#prestretch", "Enter")
    page.wait_for_timeout(500)
    page.click("#solve")
    page.wait_for_function("document.querySelector('#progress').innerText.includes('from the cache')",
                           timeout=120_000)
    page.wait_for_function(f"document.querySelector('#metrics-table tbody tr td:nth-child(2)').innerText == '{first}'",
                           timeout=120_000)
    page.close()
