"""Ctrl-C and SIGTERM: a clean stop in one line, exit 130 or 143, no temporary left, a
folder output whole or absent."""

import os
import signal
import subprocess
import sys
import time

import pytest

from servotwin.base import files, interrupt


def _raise_in(signum):
    os.kill(os.getpid(), signum)
    time.sleep(1.0)  # the handler runs at the next bytecode; the sleep is cut short


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_becomes_interrupted_with_its_exit_status(signum, status):
    with interrupt.handled(), pytest.raises(interrupt.Interrupted) as info:
        _raise_in(signum)
    assert info.value.status == status
    assert signal.getsignal(signum) is not interrupt._handler  # handlers restored


def test_a_deferred_signal_is_raised_when_the_block_ends():
    done = []
    with interrupt.handled(), pytest.raises(interrupt.Interrupted), interrupt.deferred():
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.05)
        done.append("block finished")
    assert done == ["block finished"]


def test_an_interrupted_file_leaves_neither_it_nor_a_temporary(tmp_path):
    target = tmp_path / "run.csv"
    with interrupt.handled(), pytest.raises(interrupt.Interrupted), \
            files.atomic_path(target) as tmp, open(tmp, "w") as fh:
        fh.write("t,x\n0,0\n")
        _raise_in(signal.SIGTERM)
    assert os.listdir(tmp_path) == []


def test_an_interrupted_folder_leaves_no_folder_and_no_temporary(tmp_path):
    out = tmp_path / "paper"
    with interrupt.handled(), pytest.raises(interrupt.Interrupted), \
            files.atomic_folder(out) as folder:
        files.write_text("half\n", os.path.join(folder, "a.csv"))
        _raise_in(signal.SIGINT)
    assert os.listdir(tmp_path) == []


def test_a_finished_folder_replaces_files_of_an_existing_one(tmp_path):
    out = tmp_path / "paper"
    out.mkdir()
    (out / "old.txt").write_text("kept\n")
    (out / "a.csv").write_text("old\n")
    with files.atomic_folder(out) as folder:
        files.write_text("new\n", os.path.join(folder, "a.csv"))
    assert (out / "a.csv").read_text() == "new\n" and (out / "old.txt").exists()
    assert sorted(os.listdir(tmp_path)) == ["paper"]


def _cli(args, cwd):
    return subprocess.Popen([sys.executable, "-m", "servotwin.cli", *args], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(predicate, proc, seconds=300):
    """Poll until `predicate()` or the process ends; True when the predicate held."""
    end = time.monotonic() + seconds
    while time.monotonic() < end and proc.poll() is None:
        if predicate():
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_paper_stopped_midway_leaves_no_partial_folder(tmp_path, signum, status):
    proc = _cli(["paper", "--out", str(tmp_path / "paper")], tmp_path)
    started = _wait_for(lambda: any(n.startswith(".servotwin-") for n in os.listdir(tmp_path))
                        and any(os.scandir(_temporary(tmp_path))), proc)
    assert started, proc.communicate()
    proc.send_signal(signum)
    _out, err = proc.communicate(timeout=300)
    assert proc.returncode == status, err
    assert err.splitlines() == [(f"servotwin: interrupted ({signal.Signals(signum).name}); "
                                "no output was written")]
    assert "Traceback" not in err
    assert os.listdir(tmp_path) == []  # no folder, no temporary


def _temporary(folder):
    names = [n for n in os.listdir(folder) if n.startswith(".servotwin-")]
    return os.path.join(folder, names[0]) if names else folder


def test_a_sweep_stopped_by_sigterm_writes_nothing(tmp_path):
    proc = _cli(["sweep", "msd", "--vary", "M=1:10:1000000", "--t-end", "0.5",
                 "--out", str(tmp_path / "s.nc")], tmp_path)
    time.sleep(10)  # started, and far from done (~40 s of work)
    assert proc.poll() is None
    proc.send_signal(signal.SIGTERM)
    _out, err = proc.communicate(timeout=300)
    assert proc.returncode == 143, err
    assert err.splitlines()[-1] == "servotwin: interrupted (SIGTERM); no output was written"
    assert "Traceback" not in err
    assert os.listdir(tmp_path) == []
