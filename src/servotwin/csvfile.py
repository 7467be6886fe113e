"""Reading a CSV file's rows, with one-line errors that name the file."""

import csv
import os

from .errors import InputFileError


def read_rows(path, what):
    """(file name, list of rows as lists of cells) of the CSV file `path`; `what` says
    what the file is in the messages ("record", "signal file")."""
    name = os.fspath(path)
    try:
        with open(name, newline="") as fh:
            return name, list(csv.reader(fh))
    except FileNotFoundError:
        raise InputFileError(f"{what} {name!r} does not exist") from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputFileError(f"{what} {name!r} cannot be read: {exc}") from None
