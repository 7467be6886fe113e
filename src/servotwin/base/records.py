"""Measured records: t, ComC, XJ[, FR] sampled on a uniform grid, as CSV.

Columns (a header names them; extra columns are kept as `truth`):
    t    [s]  sample time, strictly increasing, uniform
    ComC [m]  position command
    XJ   [m]  measured surface position (the transducer reading)
    FR   [N]  external load, positive opposing positive XJ (optional: unknown load)
A column may give its unit in brackets, ``XJ [mm]``; a bare column is SI. Every
error names the row (as a spreadsheet numbers it, the header being row 1).
"""

import re
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputFileError, UnitError
from . import units
from .csvfile import read_rows
from .files import write_table

COLUMNS = {"t": "s", "ComC": "m", "XJ": "m", "FR": "N"}
REQUIRED = ("t", "ComC", "XJ")
UNIFORM = 1e-6  # relative spread of the time step accepted as one uniform step
MAX_POSITION = 1.0  # [m] no flight-control actuator strokes this far: a unit slip
_HEAD = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[(.*)\])?\s*$")


@dataclass(eq=False)
class Record:
    """One record in SI. `FR` is None when the load is unknown."""

    t: np.ndarray
    ComC: np.ndarray
    XJ: np.ndarray
    FR: np.ndarray | None = None
    truth: dict = field(default_factory=dict)
    limits: dict = field(default_factory=dict)
    source: str = "record"

    @property
    def dt(self):
        return float(self.t[1] - self.t[0])

    def to_pandas(self, with_truth=False):
        import pandas as pd

        cols = {"t": self.t, "ComC": self.ComC, "XJ": self.XJ}
        if self.FR is not None:
            cols["FR"] = self.FR
        if with_truth:
            cols.update({k: v for k, v in self.truth.items() if k not in cols})
        return pd.DataFrame(cols)

    def write(self, path, with_truth=False):
        """Write CSV or Parquet, SI, whole or not at all."""
        write_table(self.to_pandas(with_truth), path)


def read(path):
    """Read and check a CSV record; raise InputFileError/UnitError naming the row."""
    name, rows = read_rows(path, "record")
    # Blank lines are skipped but keep their place in the row numbers of the messages.
    rows = [(i + 1, r) for i, r in enumerate(rows) if any(c.strip() for c in r)]
    if not rows:
        raise InputFileError(f"record {name!r} is empty; expected a header t,ComC,XJ[,FR]")
    names, scales = header(rows[0][1], name)
    data = _numbers(rows[1:], len(names), name)
    columns = {n: data[:, j] * s for j, (n, s) in enumerate(zip(names, scales))}
    return from_columns(columns, name, [number for number, _ in rows[1:]])


def check_stroke(col, value, name, row):
    """Refuse a position beyond any actuator's stroke: most likely mm read as m."""
    if abs(value) > MAX_POSITION:
        raise UnitError(f"{name}, row {row}: {col} = {value:g} m is beyond "
                        f"{MAX_POSITION:g} m; is it in mm? give the unit in the header, "
                        f"e.g. '{col} [mm]'")


def from_columns(columns, name="record", rows=None):
    """A checked Record from SI arrays by column name (t, ComC, XJ, optional FR);
    `rows` numbers the data rows in messages (default: 2, 3, ... below a header)."""
    missing = [c for c in REQUIRED if c not in columns]
    if missing:
        raise InputFileError(f"{name}: missing column(s) {', '.join(missing)}; "
                             "a record needs t, ComC, XJ (and FR if the load is known)")
    t = np.asarray(columns["t"], dtype=float)
    rows = np.arange(2, len(t) + 2) if rows is None else np.asarray(rows)
    if len(t) < 3:
        raise InputFileError(f"{name}: {len(t)} data row(s); a record needs at least 3")
    _check_finite(columns, name, rows)
    _check_time(t, name, rows)
    for col in ("ComC", "XJ"):
        big = np.flatnonzero(np.abs(columns[col]) > MAX_POSITION)
        if big.size:
            check_stroke(col, float(columns[col][big[0]]), name, rows[big[0]])
    extra = {k: np.asarray(v, float) for k, v in columns.items() if k not in COLUMNS}
    fr = columns.get("FR")
    return Record(t, np.asarray(columns["ComC"], float), np.asarray(columns["XJ"], float),
                  None if fr is None else np.asarray(fr, float), truth=extra, source=name)


def header(head, name):
    """(column names, factors to SI) from the header cells; the required columns must
    be there."""
    names, scales = _header(head, name)
    missing = [c for c in REQUIRED if c not in names]
    if missing:
        raise InputFileError(f"{name}, row 1: missing column(s) {', '.join(missing)}; "
                             "a record needs t, ComC, XJ (and FR if the load is known)")
    return names, scales


def parse_row(cells, width, name, row):
    """One data row as floats; `row` is its number as a spreadsheet shows it."""
    if len(cells) != width:
        raise InputFileError(f"{name}, row {row}: {len(cells)} values; the header has "
                             f"{width} columns")
    try:
        values = [float(c) if c.strip() else np.nan for c in cells]
    except ValueError:
        raise InputFileError(f"{name}, row {row}: {','.join(cells)!r} is not all "
                             "numbers") from None
    return values


def _header(head, name):
    names, scales = [], []
    for j, cell in enumerate(head):
        m = _HEAD.match(cell)
        if not m:
            raise InputFileError(f"{name}, row 1: column {j + 1} header {cell!r} is not a "
                                 "name with an optional [unit]")
        col, unit = m.group(1), m.group(2)
        if col in names:
            raise InputFileError(f"{name}, row 1: column {col!r} appears twice")
        names.append(col)
        scales.append(_scale(col, unit, name))
    return names, scales


def _scale(col, unit, name):
    si = COLUMNS.get(col)
    if unit is None:
        return 1.0
    if si is None:
        raise UnitError(f"{name}, row 1: column {col} [{unit}]: units are read for "
                        f"{', '.join(COLUMNS)} only; give {col} in SI without a unit")
    scale, _, problem = units.read(f"1 {unit}", (si,))
    if problem:
        problem = "cannot be read as a unit" if problem == units.UNREADABLE else problem
        raise UnitError(f"{name}, row 1: column {col} unit [{unit}] {problem}; "
                        f"{col} is in {si}")
    return scale


def _numbers(rows, width, name):
    try:  # the whole table at once; a row that is not `width` numbers falls through
        data = np.array([row for _, row in rows], dtype=float)
        if data.shape == (len(rows), width):
            return data
    except ValueError:
        pass
    # Row by row, to name the row at fault (and read empty cells as NaN runs).
    data = np.empty((len(rows), width))
    for i, (number, row) in enumerate(rows):
        data[i] = parse_row(row, width, name, number)
    return data


def _check_time(t, name, rows):
    dt = np.diff(t)
    back = np.flatnonzero(dt <= 0)
    if back.size:
        i = back[0] + 1
        raise InputFileError(f"{name}, row {rows[i]}: time {t[i]:g} s does not increase "
                             f"(previous {t[i - 1]:g} s); times must strictly increase")
    uneven = np.flatnonzero(np.abs(dt - dt[0]) > UNIFORM * dt[0] + 1e-9 * np.abs(t).max())
    if uneven.size:
        i = uneven[0] + 1
        raise InputFileError(f"{name}, row {rows[i]}: time step {dt[i - 1]:g} s differs "
                             f"from the first one {dt[0]:g} s; a record must be sampled uniformly")


def _check_finite(columns, name, rows):
    """Refuse a missing or non-finite value, naming the earliest such row, its column
    and how many rows of that column stay bad from there (a dropout is usually a run)."""
    first = None
    for col, values in columns.items():
        bad = np.flatnonzero(~np.isfinite(np.asarray(values, dtype=float)))
        if bad.size and (first is None or bad[0] < first[1][0]):
            first = (col, bad)
    if first is None:
        return
    col, bad = first
    run = _run_length(bad)
    value = float(np.asarray(columns[col], dtype=float)[bad[0]])
    through = f" through row {rows[bad[0] + run - 1]}" if run > 1 else ""
    raise InputFileError(f"{name}, row {rows[bad[0]]}: {col} is {value}{through}; every "
                         "value must be a finite number")


def _run_length(bad):
    """How many consecutive rows from the first bad one are bad."""
    steps = np.diff(bad)
    breaks = np.flatnonzero(steps != 1)
    return int(breaks[0] + 1 if breaks.size else len(bad))
