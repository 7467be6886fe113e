"""servotwin leaves matplotlib's backend to the user (a notebook's inline one, a window):
importing it and plotting change nothing. The command line writes its figures with no
display at all. Each case runs in a fresh interpreter: a backend is process-wide."""

import os
import subprocess
import sys

import pytest

import servotwin

# The children import the servotwin this suite tests (a source tree or an install).
SRC = os.path.dirname(os.path.dirname(os.path.abspath(servotwin.__file__)))
DISPLAYS = ("DISPLAY", "WAYLAND_DISPLAY", "MPLBACKEND")


def _env(**extra):
    env = {k: v for k, v in os.environ.items() if k not in DISPLAYS}
    env["PYTHONPATH"] = SRC + os.pathsep + env.get("PYTHONPATH", "")
    env.update(extra)
    return env


def _python(code, **extra):
    done = subprocess.run([sys.executable, "-c", code], env=_env(**extra),
                          capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout.strip()


PLOT = """
import servotwin as st, servotwin.base.plots
r = st.simulate(st.MSD(), "step:1mm", t_end=0.01)
r.plot()
st.compare(st.EHSA.default(), "step:0.1mm", t_end=0.01).plot()
"""


def test_a_backend_chosen_before_the_import_is_kept():
    code = "import matplotlib\nmatplotlib.use('pdf')\n" + PLOT + \
        "print(matplotlib.get_backend())"
    assert _python(code) == "pdf"


def test_a_backend_named_by_mplbackend_is_kept():
    assert _python(PLOT + "import matplotlib\nprint(matplotlib.get_backend())",
                   MPLBACKEND="svg") == "svg"


def test_importing_servotwin_leaves_the_backend_unresolved():
    # Before pyplot picks one, rcParams holds matplotlib's "choose on first use" marker;
    # a library that forced a backend would have replaced it at import.
    code = ("import matplotlib as mpl\nbefore = dict.__getitem__(mpl.rcParams, 'backend')\n"
            "import servotwin, servotwin.base.plots, servotwin.analysis.sweep\n"
            "import servotwin.analysis.validity\n"
            "print(dict.__getitem__(mpl.rcParams, 'backend') is before)")
    assert _python(code) == "True"


@pytest.mark.parametrize("display", [None, ":99"])  # none, or one that cannot be opened
def test_the_command_line_writes_a_figure_without_a_display(tmp_path, display):
    out = tmp_path / "run.png"
    extra = {} if display is None else {"DISPLAY": display}
    done = subprocess.run([sys.executable, "-m", "servotwin.cli", "simulate", "msd",
                           "--command", "step:1mm", "--t-end", "0.01", "--plot", str(out)],
                          env=_env(**extra), capture_output=True, text=True, timeout=300,
                          check=False)
    assert done.returncode == 0, done.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_only_a_command_line_process_chooses_agg(monkeypatch, capsys):
    from servotwin.cli.commands import main

    monkeypatch.delenv("MPLBACKEND", raising=False)
    assert main(["equivalent", "msd"]) == 0  # called by a program: its backend is its own
    assert "MPLBACKEND" not in os.environ
    monkeypatch.setattr("sys.argv", ["servotwin", "equivalent", "msd"])
    assert main() == 0  # the servotwin command itself
    assert os.environ["MPLBACKEND"] == "Agg"
    monkeypatch.setenv("MPLBACKEND", "svg")  # the user's choice stands
    assert main() == 0
    assert os.environ["MPLBACKEND"] == "svg"
    capsys.readouterr()
