"""The user guide's Python snippets run: every ```python block of each page of docs/guide, in order, in one
fresh namespace per page (the Rust blocks are rustdoc doctests of the facade crate, src/lib.rs)."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
GUIDE = ROOT / "docs" / "guide"
PAGES = sorted(p for p in GUIDE.glob("*.md") if p.name != "index.md")
FENCE = re.compile(r"^```(\w+)[^\n]*\n(.*?)^```\s*$", re.S | re.M)


def blocks(page: Path, language: str):
    """(line, code) of each fenced block of ``language`` in ``page``."""
    text = page.read_text(encoding="utf-8")
    return [(text.count("\n", 0, m.start()) + 2, m.group(2)) for m in FENCE.finditer(text) if m.group(1) == language]


def test_every_page_is_in_the_toctree_and_the_doctests():
    index = (GUIDE / "index.md").read_text(encoding="utf-8")
    lib = (ROOT / "src" / "lib.rs").read_text(encoding="utf-8")
    assert PAGES
    for page in PAGES:
        assert re.search(rf"^{page.stem}$", index, re.M), f"{page.name} is not in index.md's toctree"
        assert blocks(page, "python") and blocks(page, "rust"), f"{page.name}: a Python and a Rust snippet"
        assert f'include_str!("../docs/guide/{page.name}")' in lib, f"{page.name}: not included in src/lib.rs"


@pytest.mark.parametrize("page", PAGES, ids=[p.stem for p in PAGES])
def test_python_snippets_run(page):
    namespace = {"__name__": f"guide_{page.stem}"}
    for line, code in blocks(page, "python"):
        # Pad with newlines so that a traceback points at the line of the page.
        exec(compile("\n" * (line - 1) + code, str(page), "exec"), namespace)
