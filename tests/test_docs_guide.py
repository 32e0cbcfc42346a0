"""The Python blocks of the user guide run as written (from the repository root).

Every fenced ``python`` block of ``docs/guide/*.md`` is executed, in order, in one namespace per
page. A block whose first line is ``# slow`` (a torso solve) runs only under the ``slow`` marker;
one whose first line is ``# not run`` (it needs a dask cluster) is only compiled.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GUIDE = ROOT / "docs" / "guide"
BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)
PAGES = sorted(p for p in GUIDE.glob("*.md") if not p.name.startswith("_"))


def _blocks(page: Path) -> list[str]:
    return BLOCK.findall(page.read_text(encoding="utf-8"))


def _run(page: Path, *, slow: bool) -> int:
    pytest.importorskip("matplotlib")
    ran = 0
    namespace: dict[str, object] = {"__name__": f"guide_{page.stem}"}
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        for i, code in enumerate(_blocks(page)):
            compiled = compile(code, f"{page.name}[block {i}]", "exec")
            first = code.lstrip().splitlines()[0] if code.strip() else ""
            if first.startswith("# not run") or (first.startswith("# slow") and not slow):
                continue
            exec(compiled, namespace)
            ran += 1
    finally:
        os.chdir(cwd)
    return ran


def test_guide_has_a_page_per_step() -> None:
    names = {p.stem for p in PAGES}
    assert {"fabric", "bodies", "belt", "wearing", "metrics", "studies", "motion_optimization", "files",
            "performance"} <= names


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.stem)
def test_guide_blocks_run(page: Path) -> None:
    blocks = _blocks(page)
    if page.stem != "index":
        assert blocks, f"{page.name} has no Python block"
    fast = [b for b in blocks if not b.lstrip().startswith(("# slow", "# not run"))]
    assert _run(page, slow=False) == len(fast)


@pytest.mark.slow
@pytest.mark.parametrize("page", [p for p in PAGES if any(b.startswith("# slow") for b in _blocks(p))],
                         ids=lambda p: p.stem)
def test_guide_slow_blocks_run(page: Path) -> None:
    assert _run(page, slow=True) >= 1
