"""The README's Python example runs as written and gives what its comments say."""

import re
import warnings
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_runs(tmp_path, monkeypatch):
    block = re.search(r"```python\n(.*?)```", README.read_text(), re.DOTALL).group(1)
    monkeypatch.chdir(tmp_path)  # it writes run.png
    scope = {}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the example must not need a warning to be right
        exec(compile(block, str(README), "exec"), scope)  # noqa: S102 - our own README
    assert scope["eq"].msd.Krel == pytest.approx(5e8, rel=1e-12)  # GAP = 1e5 mA/m
    assert (tmp_path / "run.png").stat().st_size > 1000
    assert scope["cmp"].max_rel_diff < 0.01
    assert scope["ds"].sizes["run"] == 3
