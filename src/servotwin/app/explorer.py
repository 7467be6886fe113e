"""The explorer: one servo, its scenario and its last run, as the page edits them.

Every change goes through here as text, the way a user types it; a change that the
library refuses (a value out of range, a spec it cannot read, a set with no finite
equivalent, a time step that would be unstable) leaves the last good set and run in
place and keeps the library's message under the field's name. Nothing here knows of
the page: the tests drive it directly.
"""

import dataclasses
import io
import math
import os
import tomllib
import warnings

import numpy as np

from ..analysis.compare import compare
from ..analysis.paper import MODELS
from ..equivalence.derive import crossover
from ..errors import InputFileError, ParameterError, ServotwinError
from ..params.effect import IneffectiveParameterWarning, inactive
from . import checks, fields, scenario, traces

SCENARIO_FIELDS = tuple(scenario.SCENARIO_LABELS)


class Explorer:
    """The state of one page. `params` is the last set every field agreed on; `texts`
    what each field holds; `errors` maps a field (a parameter or a scenario field) to
    the library's message for its text; `comparison` is the last good run."""

    def __init__(self, params=None):
        self.load(params if params is not None else MODELS["ehsa"].default())

    # what the page shows -------------------------------------------------------------
    @property
    def model(self):
        return self.params.MODEL

    def groups(self):
        return fields.groups(type(self.params))

    def coefficients(self):
        """[(label, text)] of the equivalent: M, Kass, Krel, Crel, Cass, ωn, ζ, the
        -3 dB bandwidth, the crossover Krel/Cass, and the run's agreement."""
        eq, cmp = self.comparison.eq, self.comparison
        m = eq.msd
        band = bandwidth(m)
        return [("M", f"{m.M:.6g} kg"), ("Kass", f"{m.Kass:.6g} N/m"),
                ("Krel", f"{m.Krel:.6g} N/m"), ("Crel", f"{m.Crel:.6g} N·s/m"),
                ("Cass", f"{m.Cass:.6g} N·s/m"),
                ("ωn", f"{eq.wn:.5g} rad/s ({eq.wn / (2 * math.pi):.4g} Hz)"),
                ("ζ", f"{eq.zeta:.4g}"),
                ("bandwidth", _bandwidth_text(band)),
                ("crossover", f"{crossover(m):.5g} rad/s"),
                ("max rel diff", f"{cmp.max_rel_diff:.3%}"), ("NRMSE", f"{cmp.nrmse:.3%}"),
                ("limits reached", ", ".join(cmp.full.limits_reached) or "none")]

    def checks(self):
        return checks.rows(self.comparison)

    def notes(self):
        """The library's notes on the run, then the step-size warnings it gave."""
        return [*checks.notes(self.comparison), *self.warnings]

    def traces(self):
        return traces.of(self.comparison)

    def idle(self):
        """{name: why} of the parameters the set's configuration does not use (TSV of a
        second-order valve, BE of an incompressible fluid...)."""
        out = {}
        for name in self.params.names():
            rule = inactive(self.params, name)
            if rule is not None:
                out[name] = f"no effect {rule.why}"
        return out

    # changes --------------------------------------------------------------------------
    def load(self, params):
        """Start over from the set `params` and the scenario sized to it."""
        run_scenario = scenario.sized(params)
        comparison, caught = _run(params, run_scenario)
        self.params, self.scenario = params, run_scenario
        self.comparison, self.warnings = comparison, caught
        self.texts = {name: fields.text_of(params, name) for name in params.names()}
        self.texts.update({k: getattr(run_scenario, k) for k in SCENARIO_FIELDS})
        self.errors = {}

    def set_model(self, model):
        """Switch to the default set of `model` ('ehsa' or 'ema')."""
        if model not in MODELS:
            raise ParameterError(f"model {model!r} is not allowed; use one of "
                                 f"{', '.join(MODELS)}")
        if model != self.model:
            self.load(MODELS[model].default())

    def set(self, name, text):
        """Type `text` into the field `name` (a parameter or one of SCENARIO_FIELDS).
        True when it was taken; otherwise errors[name] says why."""
        self.texts[name] = text
        try:
            params, run_scenario = self._with(name, text)
            comparison, caught = _run(params, run_scenario)
        except ServotwinError as exc:
            self.errors[name] = str(exc)
            return False
        self.errors.pop(name, None)
        self.params, self.scenario = params, run_scenario
        self.comparison, self.warnings = comparison, caught
        self._retry()
        return True

    def _with(self, name, text):
        if name in SCENARIO_FIELDS:
            return self.params, dataclasses.replace(self.scenario, **{name: text})
        value = fields.value_of(type(self.params), name, text)
        if isinstance(value, str):  # a switch: read by the library
            with warnings.catch_warnings():
                # what a switch leaves idle, idle() says beside each field
                warnings.simplefilter("ignore", IneffectiveParameterWarning)
                return self.params.replace(**{name: value}), self.scenario
        # A number, read in its unit already (fields.si): the set checks it as given
        # in SI, with the same message as --set NAME='TEXT UNIT'.
        return dataclasses.replace(self.params, **{name: value}), self.scenario

    def _retry(self):
        """Fields refused before may fit now (FDJ once FSJ was raised): take them."""
        for name in list(self.errors):
            if name in self.errors:
                self.set(name, self.texts[name])

    # files ----------------------------------------------------------------------------
    def upload_params(self, filename, data):
        """Read a parameter file (TOML bytes, as `servotwin params` writes it). Its
        `model` key chooses the model (the current one when it has none)."""
        table = _toml(filename, data)
        model = table.pop("model", self.model)
        self.load(_labelled(filename, lambda: _model(filename, model).from_dict(table)))

    def upload_datasheet(self, filename, data):
        """Build a set from a datasheet (TOML bytes: DESIGN §7.1 for the EHSA, §7.3 for
        the EMA, told apart by their tables), as `servotwin params MODEL --datasheet`
        does."""
        table = _toml(filename, data)
        cls = MODELS[datasheet_model(filename, table)]
        try:
            params = cls.from_datasheet(table)
        except ServotwinError as exc:
            # Named as `--datasheet FILENAME` names it, not as a table in memory.
            text = str(exc).replace("datasheet: ", f"datasheet {filename!r}: ", 1)
            raise type(exc)(text) from None
        self.load(params)

    def params_toml(self):
        """The current set as a parameter file that `--params` reads back exactly."""
        return self.params.to_toml()

    def csv_text(self):
        """The last run, full and equivalent side by side, in SI (as `compare --out`)."""
        return self.comparison.to_pandas().to_csv(index=False, float_format="%.10g")

    def figure_png(self):
        return png(self.comparison.plot())

    # analyses on demand ---------------------------------------------------------------
    def validity(self, x="", y="", n=20):
        """The validity map of the current set over axes given as the command line's
        NAME:LO:HI[:N] (blank: the library's default axes)."""
        from ..analysis import validity

        ax = validity.parse_axis(self.params, x, n) if x.strip() else None
        ay = validity.parse_axis(self.params, y, n) if y.strip() else None
        return validity.validity_map(self.params, ax, ay, n=n)

    def frequency_response(self):
        from ..analysis import freqresp

        return freqresp.analyse(self.params)


def _run(params, run_scenario):
    """compare() on the scenario, with the step-size warnings it raised as text."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            cmp = compare(params, *run_scenario.run_arguments(params))
        except (ArithmeticError, np.linalg.LinAlgError) as exc:
            suspects = ", ".join(params.far_from_default()) or "none far from the defaults"
            raise ParameterError(f"{params.MODEL}: these parameters give no finite run "
                                 f"({exc}); look at {suspects}") from None
    return cmp, [str(w.message) for w in caught if issubclass(w.category, UserWarning)]


def read_params(path):
    """The set in the parameter file `path`, of the model its `model` key names (the
    EHSA when it names none), read as `--params` reads it."""
    table = _toml(os.fspath(path), _bytes(path, "--params"))
    return _model(os.fspath(path), table.get("model", "ehsa")).read(path)


def read_datasheet(path):
    """The set built from the datasheet `path`, of the model its tables belong to."""
    table = _toml(os.fspath(path), _bytes(path, "--datasheet"))
    return MODELS[datasheet_model(os.fspath(path), table)].from_datasheet(path)


# The tables of each model's datasheet (DESIGN §7.1, §7.3); a sheet is of the model whose
# tables it has.
DATASHEET_TABLES = {"ehsa": ("servovalve", "cylinder"),
                    "ema": ("motor", "drive", "transmission")}


def datasheet_model(filename, table):
    found = [m for m, names in DATASHEET_TABLES.items() if any(n in table for n in names)]
    if len(found) != 1:
        known = "; ".join(f"{m.upper()}: [{'], ['.join(n)}]" for m, n in DATASHEET_TABLES.items())
        raise InputFileError(f"{filename!r}: cannot tell which servo this datasheet is of "
                             f"(tables {', '.join(sorted(table)) or 'none'}); use the tables "
                             f"of one model, {known}")
    return found[0]


def _model(filename, model):
    if model not in MODELS:
        raise ParameterError(f"{filename!r}: model = {model!r} is not allowed; use one of "
                             f"{', '.join(MODELS)}")
    return MODELS[model]


def _labelled(filename, make):
    """make(), a library error on it prefixed with the file's name."""
    try:
        return make()
    except ServotwinError as exc:
        raise type(exc)(f"{filename!r}: {exc}") from None


def _bytes(path, option):
    try:
        with open(path, "rb") as fh:
            return fh.read()
    except FileNotFoundError:
        raise InputFileError(f"{option}: file {os.fspath(path)!r} does not exist") from None
    except OSError as exc:
        raise InputFileError(f"{option}: cannot read {os.fspath(path)!r}: "
                             f"{exc.strerror}") from None


def _toml(filename, data):
    try:
        return tomllib.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputFileError(f"cannot read {filename!r} as TOML: {exc}") from None


def bandwidth(msd):
    """The -3 dB (half-power) bandwidth [rad/s] of x/y = (Crel s + Krel)/(M s² + C s + K)
    of the mass-spring-damper `msd` (C = Cass + Crel, K = Kass + Krel), in closed form:
    |x/y|² = (Krel/K)²/2 at u = ω² solves
        Krel² M² u² + (Krel² (C² − 2 K M) − 2 K² Crel²) u − K² Krel² = 0,
    whose one positive root is the crossing (the constant term is negative). NaN when
    Krel = 0 (no response to the command). A slider redraws it at every step, where
    python-control's numerical search costs 6 ms."""
    m = msd
    c, k = m.Cass + m.Crel, m.Kass + m.Krel
    if m.Krel <= 0:
        return math.nan
    # products, not powers: an overflow is then inf (and NaN out), not an exception
    a = m.Krel * m.M * m.Krel * m.M
    b = m.Krel * m.Krel * (c * c - 2 * k * m.M) - 2 * k * m.Crel * k * m.Crel
    q = -(k * m.Krel * k * m.Krel)
    root = math.sqrt(b * b - 4 * a * q) if math.isfinite(b * b - 4 * a * q) else math.inf
    # the positive root, in the form that does not cancel when b > 0
    u = -2 * q / (b + root) if b > 0 else (root - b) / (2 * a)
    return math.sqrt(u) if math.isfinite(u) and u > 0 else math.nan


def _bandwidth_text(w):
    if not math.isfinite(w):
        return "not reached"
    return f"{w:.5g} rad/s ({w / (2 * math.pi):.4g} Hz)"


def png(fig, dpi=110):
    """A matplotlib figure as PNG bytes; the figure is closed."""
    from ..base.plots import plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return buf.getvalue()
