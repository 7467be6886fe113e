"""Reading a CSV file's rows, with one-line errors that name the file."""

import csv
import io
import os

from ..errors import InputFileError
from .readers import max_table_bytes, read_text


def read_rows(path, what):
    """(file name, list of rows as lists of cells) of the CSV file `path`; `what` says
    what the file is in the messages ("record", "signal file"). The file must be a
    regular UTF-8 file (a BOM is allowed) of at most readers.max_table_bytes()."""
    text = read_text(path, what, max_table_bytes())
    name = os.fspath(path)
    try:
        return name, list(csv.reader(io.StringIO(text, newline="")))
    except csv.Error as exc:
        raise InputFileError(f"{what} {name!r} cannot be read: {exc}") from None
