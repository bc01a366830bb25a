"""The README's Python example runs as shown."""

import re

from conftest import REPO


def test_readme_example(tmp_path, monkeypatch):
    text = (REPO / "README.md").read_text()
    m = re.search(r"<!-- python-example[^>]*-->\s*```python\n(.*?)```", text, re.S)
    assert m, "README.md has no python-example block"
    code = m.group(1)
    assert 5 <= len(code.strip().splitlines()) <= 12
    monkeypatch.chdir(tmp_path)
    ns = {}
    exec(compile(code, "README.md", "exec"), ns)
    assert (tmp_path / "sky_rule.json").exists()
    assert ns["rule"].directions.shape == (64, 3)
    assert len(ns["lights"]) == 64
