"""The README's Python quick start runs as written (so it cannot rot)."""

import re
from pathlib import Path


def test_readme_python_blocks_run():
    text = (Path(__file__).parents[2] / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "the README has a Python quick start"
    for code in blocks:
        namespace: dict = {}
        exec(compile(code, "README.md", "exec"), namespace)
        run = namespace["run"]
        assert run.velocity.shape == (400, 6)
        assert run.error.shape == (400, 8)
        assert run.cMo.shape == (400, 4, 4)
        assert namespace["L"].shape == (2, 6)
