"""Output files are written whole or not at all: into a temporary file beside the
target, then renamed over it."""

import contextlib
import math
import os
import tempfile

from .errors import OutputFileError

FORMATS = {".csv", ".parquet"}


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
        fd, tmp = tempfile.mkstemp(prefix=".servotwin-", suffix=suffix, dir=folder)
        os.close(fd)
        yield tmp
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputFileError(f"output {path!r} cannot be written: {exc.strerror or exc}") from None
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.remove(tmp)


def check_output(path, allowed=FORMATS, what="--out"):
    """Refuse an output path whose kind we cannot write, before any work is done."""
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
    ext = check_output(path)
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
