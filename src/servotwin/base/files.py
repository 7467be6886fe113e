"""Output files are written whole or not at all: into a temporary file (or folder)
beside the target, then renamed over it; with the permissions the user's umask gives,
as any other program's files.

An error names the output by `what`, the caller's argument ("out", "path"); the command
line names its flag instead (cli_common.flag_wording)."""

import contextlib
import math
import os
import shutil
import tempfile

from ..errors import OutputFileError
from . import interrupt

FORMATS = {".csv", ".parquet"}


def umask():
    """The process's umask (read by setting it and setting it back)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path to write; on success it becomes `path`."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise OutputFileError(f"output {path!r}: folder {folder!r} does not exist")
    suffix = os.path.splitext(path)[1]
    tmp = None
    try:
        with interrupt.deferred():  # a signal here would leave a temporary nobody knows
            fd, tmp = tempfile.mkstemp(prefix=".servotwin-", suffix=suffix, dir=folder)
        os.close(fd)
        yield tmp
        os.chmod(tmp, 0o666 & ~umask())  # mkstemp makes 0600
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputFileError(f"output {path!r} cannot be written: {exc.strerror or exc}") from None
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.remove(tmp)


def check_folder(path, what="out"):
    """Refuse, before any work, an output folder that cannot be made or written: its
    parent must exist (missing parents are not made, as for files), and it must be a
    folder if it exists."""
    path = os.fspath(path)
    if not path.strip():
        raise OutputFileError(f"{what}: an empty name; give a folder")
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise OutputFileError(f"{what}: folder {parent!r} does not exist")
    if os.path.exists(path) and not os.path.isdir(path):
        raise OutputFileError(f"{what}: {path!r} is a file; give a folder")
    target = path if os.path.isdir(path) else parent
    if not os.access(target, os.W_OK):
        raise OutputFileError(f"{what}: folder {target!r} is not writable")
    return path


@contextlib.contextmanager
def atomic_folder(path, what="out"):
    """Yield a temporary folder to fill; on success its files are put in `path` (made
    if it does not exist), all of them or, on an error or an interrupt, none."""
    path = check_folder(path, what)
    parent = os.path.dirname(os.path.abspath(path))
    tmp = None
    try:
        with interrupt.deferred():
            tmp = tempfile.mkdtemp(prefix=".servotwin-", dir=parent)
        yield tmp
        with interrupt.deferred():
            _commit(tmp, path)
    except OSError as exc:
        raise OutputFileError(f"{what} {path!r} cannot be written: {exc.strerror or exc}") from None
    finally:
        if tmp is not None and os.path.exists(tmp):
            shutil.rmtree(tmp, ignore_errors=True)


def _commit(tmp, path):
    if not os.path.exists(path):
        os.chmod(tmp, 0o777 & ~umask())  # mkdtemp makes 0700
        os.rename(tmp, path)
        return
    for name in sorted(os.listdir(tmp)):
        os.replace(os.path.join(tmp, name), os.path.join(path, name))


def check_output(path, allowed=FORMATS, what="out"):
    """Refuse an output path whose kind we cannot write, before any work is done."""
    if not os.fspath(path).strip():
        raise OutputFileError(f"{what}: an empty name; give a file name ending in one of "
                              f"{', '.join(sorted(allowed))}")
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in allowed:
        raise OutputFileError(f"{what}: {os.fspath(path)!r} must end in one of "
                              f"{', '.join(sorted(allowed))}")
    folder = os.path.dirname(os.path.abspath(os.fspath(path)))
    if not os.path.isdir(folder):
        raise OutputFileError(f"{what}: folder {folder!r} does not exist")
    if os.path.isdir(path):
        raise OutputFileError(f"{what}: {os.fspath(path)!r} is a folder; give a file name")
    if not os.access(folder, os.W_OK):
        raise OutputFileError(f"{what}: folder {folder!r} is not writable")
    return ext


def write_table(frame, path):
    """Write a pandas DataFrame as CSV or Parquet, whole or not at all."""
    ext = check_output(path, FORMATS, "path")
    with atomic_path(path) as tmp:
        if ext == ".csv":
            frame.to_csv(tmp, index=False, float_format="%.10g")
        else:
            frame.to_parquet(tmp, index=False)


def write_text(text, path):
    with atomic_path(path) as tmp, open(tmp, "w") as fh:
        fh.write(text)


def json_text(obj):
    """`obj` as strict JSON text: NaN and infinities (a metric that does not apply, a
    limit that is off) become null, which every JSON reader accepts."""
    import json

    return json.dumps(_finite(obj), indent=2, allow_nan=False)


def _finite(obj):
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj
