"""The documentation site builds with `mkdocs build --strict`, every tutorial executed
(markdown-exec), the API reference from the docstrings (mkdocstrings): a broken example
or a broken reference fails this test, and so CI."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import servotwin

pytest.importorskip("mkdocs")
pytest.importorskip("markdown_exec")
pytest.importorskip("mkdocstrings")

ROOT = Path(__file__).resolve().parent.parent
# What each executed page must show: the numbers its code computes, not its source.
EXECUTED = {
    "index.html": ["final XJ", "limits met"],
    "tutorials/notebook/index.html": ["trim under 4 kN: XJ = -0.0800 mm", "data:image/png",
                                      "a list of two arrays is read as one command per run"],
    "tutorials/datasheet-to-validity/index.html": ["axes: ", "max_rel_diff &lt; 5%",
                                                   "data:image/png"],
    "tutorials/loop-design/index.html": ["phase margin", "data:image/png"],
    "tutorials/monitoring/index.html": ["first alarm at 0.1", "Krel &lt; 80 % of its baseline"],
    "tutorials/fmu/index.html": ["largest difference over the run"],
    "parameters/index.html": ["<code>GAP</code>", "<code>KT</code>", "<code>Krel</code>"],
    "api/index.html": ["servotwin.simulate", "first_alarm_t", "to_xarray"],
}


def build(config, out):
    """`mkdocs build --strict` of `config` into `out` with the servotwin this test
    imports (installed, or the source tree's with its core built)."""
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1",
           "PYTHONPATH": os.pathsep.join([str(Path(servotwin.__file__).parent.parent),
                                          os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f",
                           str(config), "-d", str(out)], cwd=config.parent, env=env,
                          capture_output=True, text=True, timeout=900, check=False)


def test_the_site_builds_strictly_with_every_tutorial_executed(tmp_path):
    done = build(ROOT / "mkdocs.yml", tmp_path / "site")
    assert done.returncode == 0, done.stderr[-3000:]
    for page, shown in EXECUTED.items():
        html = (tmp_path / "site" / page).read_text(encoding="utf-8")
        assert "Traceback" not in html, page
        for text in shown:
            assert text in html, f"{page} lacks {text!r}"


def test_a_broken_example_fails_the_strict_build(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "index.md").write_text(
        "# broken\n\n```python exec=\"on\"\nimport servotwin as st\n"
        "st.simulate(st.EHSA.default(), 'step:9kN')\n```\n", encoding="utf-8")
    (tmp_path / "mkdocs.yml").write_text(
        "site_name: broken\nplugins:\n  - markdown-exec\nmarkdown_extensions:\n"
        "  - pymdownx.superfences\n", encoding="utf-8")
    done = build(tmp_path / "mkdocs.yml", tmp_path / "site")
    assert done.returncode != 0
    assert "is in N" in done.stderr + done.stdout  # servotwin's own one-line refusal
