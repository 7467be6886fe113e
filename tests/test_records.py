"""Records in and out: a round trip, and every malformed record refused with the row
named and nothing written."""

import os

import numpy as np
import pytest

from servotwin import InputFileError, UnitError
from servotwin.base import records
from servotwin.cli.commands import main

T = np.array([0.0, 1e-4, 2e-4, 3e-4, 4e-4, 5e-4])


def _write(tmp_path, text, name="rec.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _csv(rows, head="t,ComC,XJ,FR"):
    return head + "\n" + "\n".join(",".join(f"{v!r}" if isinstance(v, float) else str(v)
                                            for v in row) for row in rows) + "\n"


GOOD = [(float(t), 1e-4, 0.9e-4, 10.0) for t in T]


def test_round_trip(tmp_path):
    rec = records.from_columns({"t": T, "ComC": T * 2.0, "XJ": T * 1.5, "FR": T * 1e3})
    path = tmp_path / "r.csv"
    rec.write(path)
    back = records.read(path)
    for name in ("t", "ComC", "XJ", "FR"):
        assert np.allclose(getattr(back, name), getattr(rec, name), rtol=1e-9, atol=0)
    assert back.dt == pytest.approx(1e-4)


def test_units_in_the_header_are_converted(tmp_path):
    rows = [(float(t * 1e3), 0.1, 0.09, 0.01) for t in T]
    back = records.read(_write(tmp_path, _csv(rows, "t [ms],ComC [mm],XJ [mm],FR [kN]")))
    assert back.t[1] == pytest.approx(1e-4) and back.ComC[0] == pytest.approx(1e-4)
    assert back.FR[0] == pytest.approx(10.0)


def test_load_is_optional(tmp_path):
    back = records.read(_write(tmp_path, _csv([r[:3] for r in GOOD], "t,ComC,XJ")))
    assert back.FR is None


@pytest.mark.parametrize("text, error, words", [
    (_csv([r[:2] for r in GOOD], "t,ComC"), InputFileError, ["row 1", "XJ"]),
    (_csv(GOOD[:3] + [(1e-4, 0.0, 0.0, 0.0)] + GOOD[4:]), InputFileError,
     ["row 5", "does not increase"]),
    (_csv(GOOD[:2] + [(2e-4, 1e-4, "nan", 0.0), (3e-4, 1e-4, "", 0.0)] + GOOD[4:]),
     InputFileError, ["row 4", "XJ is nan through row 5"]),
    (_csv(GOOD[:2] + [(2e-4, 1e-4, "nan", 0.0), GOOD[3], (4e-4, "inf", 0.0, 0.0)] + GOOD[5:]),
     InputFileError, ["row 4:", "XJ is nan;"]),  # the earliest bad row, whatever its column
    (_csv(GOOD, "t,ComC,XJ [N],FR"), UnitError, ["row 1", "XJ", "[N]"]),
    (_csv([(r[0], 0.1, 90.0, 0.0) for r in GOOD]), UnitError, ["row 2", "XJ", "mm"]),
    (_csv(GOOD[:3] + [(3.5e-4, 0.0, 0.0, 0.0)] + GOOD[4:]), InputFileError,
     ["row 5", "uniformly"]),
    (_csv(GOOD[:2] + [(2e-4, "abc", 0.0, 0.0)] + GOOD[3:]), InputFileError,
     ["row 4", "not all numbers"]),
    (_csv(GOOD[:2] + [(2e-4, 0.0)] + GOOD[3:]), InputFileError, ["row 4", "2 values"]),
    ("", InputFileError, ["empty"]),
    # A unit on a column the reader does not convert would be dropped without a word.
    (_csv([(*r, 1.0) for r in GOOD], "t,ComC,XJ,FR,XS [mm]"), UnitError,
     ["row 1", "XS [mm]", "SI"]),
])
def test_malformed_records_name_the_row(tmp_path, text, error, words):
    with pytest.raises(error) as info:
        records.read(_write(tmp_path, text))
    message = str(info.value)
    assert "\n" not in message
    for word in words:
        assert word in message


def test_a_blank_line_keeps_the_row_numbers(tmp_path):
    text = _csv(GOOD).replace("\n", "\n\n", 1)  # a blank line after the header
    text = text.replace("0.0003,", "0.00035,")
    with pytest.raises(InputFileError, match="row 6"):
        records.read(_write(tmp_path, text))


def test_missing_file():
    with pytest.raises(InputFileError, match="does not exist"):
        records.read("/nonexistent/rec.csv")


def test_cli_writes_nothing_for_a_bad_record(tmp_path, capsys):
    bad = _write(tmp_path, _csv(GOOD[:3] + [(1e-4, 0.0, 0.0, 0.0)] + GOOD[4:]))
    out = tmp_path / "residual.csv"
    assert main(["monitor", str(bad), "--model", "msd", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("servotwin: error:") and "row 5" in err and err.count("\n") == 1
    assert sorted(os.listdir(tmp_path)) == ["rec.csv"]


def test_cli_writes_the_residuals_of_a_good_record(tmp_path, capsys):
    good = _write(tmp_path, _csv(GOOD))
    out = tmp_path / "residual.csv"
    assert main(["monitor", str(good), "--model", "msd", "--out", str(out)]) == 0
    back = out.read_text().splitlines()
    assert back[0] == "t,residual,flags" and len(back) == 7
