"""Sphinx configuration of the user guide (Markdown sources through myst-parser).

Built by ``scripts/test.sh``: ``python -m sphinx -W --keep-going -b html docs/guide target/guide``. The
``python`` blocks of every page are run by ``tests/python/test_guide.py``, the ``rust`` blocks as rustdoc
doctests of the facade crate (``src/lib.rs``).
"""

project = "visual-servoing"
author = "the visual-servoing authors"
copyright = "the visual-servoing authors, MIT OR Apache-2.0"

extensions = ["myst_parser"]
source_suffix = {".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build"]
# Headings become link targets (`[text](laws.md#the-desired-interaction-matrix)`).
myst_heading_anchors = 3
html_theme = "alabaster"
html_static_path: list = []
