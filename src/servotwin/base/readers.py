"""Reading an input file whole, within bounds: a regular file (not /dev/zero, a FIFO or
a folder), no larger than its kind allows, UTF-8 with or without the byte-order mark
that Excel and Notepad write. Errors are one line naming the file."""

import os
import stat

from ..errors import InputFileError
from . import memory

# A parameter file is ~40 lines: 1 MiB leaves room for any comment and refuses junk.
MAX_PARAMS_BYTES = 2**20
# A table's cells cost ~30 times their text once read (Python strings, lists, floats):
# the largest table keeps that within the memory budget (~150 MiB here), 256 MiB at most.
TABLE_EXPANSION = 32


def max_table_bytes():
    return int(min(2**28, memory.budget() / TABLE_EXPANSION))


def read_text(path, what, limit):
    """The text of the file `path`, refused unless it is a regular file of at most
    `limit` bytes in UTF-8 (a leading BOM is dropped); `what` names it in messages."""
    name = os.fspath(path)
    try:
        # stat before open: opening a FIFO would wait for a writer.
        _check_kind(os.stat(name), name, what, limit)
        with open(name, "rb") as fh:
            _check_kind(os.fstat(fh.fileno()), name, what, limit)
            data = fh.read(limit + 1)
    except FileNotFoundError:
        raise InputFileError(f"{what} {name!r} does not exist") from None
    except IsADirectoryError:
        raise InputFileError(f"{what} {name!r} is a folder; give a file") from None
    except OSError as exc:
        raise InputFileError(f"{what} {name!r} cannot be read: {exc.strerror or exc}") from None
    if len(data) > limit:  # it grew while being read
        raise InputFileError(f"{what} {name!r} is more than the {limit / 2**20:.3g} MiB allowed")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputFileError(f"{what} {name!r} is not UTF-8 text (byte {exc.start}); save it "
                             "as UTF-8") from None


def _check_kind(info, name, what, limit):
    if stat.S_ISDIR(info.st_mode):
        raise InputFileError(f"{what} {name!r} is a folder; give a file")
    if not stat.S_ISREG(info.st_mode):
        raise InputFileError(f"{what} {name!r} is not a regular file (a device or a pipe); "
                             "give a file")
    if info.st_size > limit:
        raise InputFileError(f"{what} {name!r} is {info.st_size / 2**20:.3g} MiB, more than "
                             f"the {limit / 2**20:.3g} MiB allowed")
