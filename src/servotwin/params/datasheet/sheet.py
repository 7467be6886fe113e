"""A datasheet as read: its tables and entries checked against what a model reads, each
amount in SI from the text an engineer wrote ("38 L/min", "3000 psi", "5 mm/rev").

An amount carries its unit, as on the datasheet it is copied from: a bare number is
taken only where the entry is a ratio (a damping ratio, a gear ratio).
"""

import difflib
import json
import math
import os
import re
import tomllib
from dataclasses import dataclass

from ...base.units import UNREADABLE, read
from ...errors import InputFileError, ParameterError, UnitError

_RATIO = re.compile(r"^\s*([-+]?[\d.]+(?:[eE][-+]?\d+)?)\s*:\s*([-+]?[\d.]+(?:[eE][-+]?\d+)?)\s*$")


@dataclass(frozen=True)
class Entry:
    """What a datasheet entry may hold: its SI units (the first that fits is used; ''
    for a ratio), whether it must be there, whether zero is allowed, an example."""

    kinds: tuple
    example: str
    required: bool = True
    zero_ok: bool = False

    @property
    def ratio(self):
        return self.kinds == ("",)


class Sheet:
    """The entries of one datasheet, read against `schema` ({table: {key: Entry}})."""

    def __init__(self, data, name, schema):
        self.name, self.schema = name, schema
        self.data = data
        self._check_layout()

    # reading --------------------------------------------------------------------------
    @classmethod
    def load(cls, source, schema):
        """From a TOML file (a path) or a dict of tables."""
        if isinstance(source, dict):
            return cls(source, "datasheet", schema)
        if not isinstance(source, (str, os.PathLike)):
            raise InputFileError(f"datasheet: expected a TOML file's path or a dict of tables, "
                                 f"not {type(source).__name__}")
        name = os.fspath(source)
        try:
            with open(source, "rb") as fh:
                data = tomllib.load(fh)
        except FileNotFoundError:
            raise InputFileError(f"datasheet: file {name!r} does not exist") from None
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
            raise InputFileError(f"datasheet: cannot read {name!r} as TOML: {exc}") from None
        return cls(data, f"datasheet {name!r}", schema)

    def _check_layout(self):
        """Unknown tables or entries (a typo) and missing required ones: one line each."""
        unknown, missing = [], []
        for table, entries in self.data.items():
            if table not in self.schema:
                unknown.append(f"[{table}]{_close(table, self.schema)}")
            elif not isinstance(entries, dict):
                raise ParameterError(f"{self.name}: {table} = {entries!r} is not a table; "
                                     f"write [{table}] and its entries under it")
            else:
                unknown += [f"{table}.{key}{_close(key, self.schema[table])}"
                            for key in entries if key not in self.schema[table]]
        if unknown:
            raise ParameterError(f"{self.name}: unknown {', '.join(unknown)}; known tables "
                                 f"are {', '.join(f'[{t}]' for t in self.schema)}")
        for table, entries in self.schema.items():
            missing += [f"{table}.{key} (e.g. {key} = {entry.example})"
                        for key, entry in entries.items()
                        if entry.required and not self.has(table, key)]
        if missing:
            raise ParameterError(f"{self.name}: missing {', '.join(missing)}")

    def has(self, table, key):
        return key in self.data.get(table, {})

    def text(self, table, key):
        """The entry as the datasheet wrote it, for the comments of a parameter file."""
        value = self.data[table][key]
        # JSON's quoting is TOML's basic string: a newline in the value stays inside it.
        return f"{key} = {json.dumps(value, ensure_ascii=False)}"

    def get(self, table, key, default=None):
        """(value in SI, the SI unit it was read in); `default` (SI) when absent."""
        entry = self.schema[table][key]
        if not self.has(table, key):
            return default, entry.kinds[0]
        where = f"{self.name}: {table}.{key} = {self.data[table][key]!r}"
        value, unit = self._amount(self.data[table][key], entry, where)
        if not math.isfinite(value) or value < 0 or (value == 0 and not entry.zero_ok):
            allowed = ">= 0" if entry.zero_ok else "> 0"
            raise ParameterError(f"{where} is not allowed; use a finite value {allowed}, "
                                 f"e.g. {entry.example}")
        return value, unit

    def _amount(self, given, entry, where):
        if isinstance(given, bool) or not isinstance(given, (str, int, float)):
            raise ParameterError(f"{where} is not an amount; write it as text with its unit, "
                                 f"e.g. {entry.example}")
        if entry.ratio:
            return _ratio(given, where, entry), ""
        if not isinstance(given, str) or _is_number(given):
            raise UnitError(f"{where} has no unit; a datasheet amount carries its unit, "
                            f"e.g. {entry.example}")
        value, unit, problem = read(given.strip(), entry.kinds)
        if problem == UNREADABLE:
            raise UnitError(f"{where} cannot be read as a quantity; e.g. {entry.example}")
        if problem:
            raise UnitError(f"{where} {problem}; give it in a unit of {' or '.join(entry.kinds)}, "
                            f"e.g. {entry.example}")
        return value, unit


def _ratio(given, where, entry):
    """A bare ratio: 0.7, "0.7" or, for a gear, "4:1"."""
    if isinstance(given, (int, float)):
        return float(given)
    match = _RATIO.match(given)
    if match:
        num, den = float(match.group(1)), float(match.group(2))
        if den > 0:
            return num / den
    if _is_number(given):
        return float(given)
    raise ParameterError(f"{where} is not a ratio; give a bare number, e.g. {entry.example}")


def _is_number(text):
    try:
        float(text)
    except ValueError:
        return False
    return True


def _close(name, known):
    close = difflib.get_close_matches(name, list(known), n=1)
    return f" (did you mean {close[0]}?)" if close else ""
