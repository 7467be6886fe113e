"""The scenario of a live run: command and load as the command line's SPECs, the run's
length and its time step, each as the text the page holds.

Defaults are sized to the actuator (DESIGN §7.4), not taken from the paper's servo:
- command: a step of 90 % of the largest step that reaches no limit
  (equivalence.linear_step) or of the end stop, whichever is smaller, rounded down to
  two digits (the paper's 0.9 mm for its EHSA, whose linear step is 1 mm; 0.9 mm for
  a servo without limits);
- run length: the library's sized to the actuator (simulate.sized_t_end: 7.5 slowest
  time constants of the equivalent, at least 0.05 s), rounded up to a
  1-2-5 value (the paper's 0.05 s for its EHSA, whose slowest pole is at 175 rad/s):
  its 2 % settling time lies well inside the run, and by the end the slow mode has
  decayed to exp(-7.5) = 0.06 % of the step (0.05 s for a servo that does not
  return, Krel + Kass = 0);
- time step: "auto", the library's default or finer where the model's fastest mode
  asks for it (linear.accurate_dt).
"""

import math
from dataclasses import dataclass

from ..analysis.linear import accurate_dt
from ..base.units import to_si
from ..equivalence.derive import linear_step
from ..errors import StepSizeError
from ..models import signals
from ..simulation.simulate import sized_t_end
from .fields import number_text

# The fields of a scenario, with what each takes (the page's tooltips).
SCENARIO_LABELS = {
    "command": "position command ComC as a SPEC: step:0.9mm, ramp:0.1m/s@10ms, sine:1mm,5Hz, "
               "chirp:0.1mm,1Hz,100Hz, csv:PATH, or a sum joined by +",
    "load": "external load FR as a SPEC (positive opposes positive motion), e.g. step:8kN; "
            "blank: none",
    "t_end": "run length, e.g. 0.05 s or 50 ms",
    "dt": "time step, e.g. 10 us; auto: the default or finer, as the model's fastest mode asks",
}
STEP_SHARE = 0.9
PAPER_STEP = 9e-4  # [m] the step of a servo with no limit at all (the paper's step case)
AUTO = "auto"
# A live run longer than this is refused: it would hold the page for seconds.
MAX_LIVE_STEPS = 1_000_000


@dataclass(frozen=True)
class Scenario:
    """Texts as typed: command and load SPECs ('' for none), t_end and dt (times, units
    allowed; dt may be AUTO)."""

    command: str
    load: str = ""
    t_end: str = "0.05 s"
    dt: str = AUTO

    def command_signal(self):
        return signals.parse(self.command, "command") if self.command.strip() else None

    def load_signal(self):
        return signals.parse(self.load, "load") if self.load.strip() else None

    def t_end_s(self):
        return _positive_time("--t-end", self.t_end)

    def dt_s(self, p):
        """The time step [s] for the set `p`."""
        if self.dt.strip().lower() == AUTO:
            return accurate_dt(p)
        return _positive_time("--dt", self.dt)

    def run_arguments(self, p):
        """(command, load, t_end, dt) for compare(), every text read and the run's size
        checked."""
        command, load = self.command_signal(), self.load_signal()
        t_end, dt = self.t_end_s(), self.dt_s(p)
        steps = t_end / dt
        if steps > MAX_LIVE_STEPS:
            raise StepSizeError(f"t_end/dt = {steps:.3g} steps is more than the live view's "
                                f"{MAX_LIVE_STEPS:g}; shorten t_end or raise dt")
        return command, load, t_end, dt


def _positive_time(option, text):
    value = to_si(option, text, "s")
    if not (math.isfinite(value) and value > 0):
        raise StepSizeError(f"{option} = {text!r} is not allowed; use a positive time")
    return value


def sized(p):
    """The default scenario of the full-model set `p` (see the module's docstring)."""
    step = STEP_SHARE * min(linear_step(p), p.XJM)
    step = step if math.isfinite(step) else PAPER_STEP
    length = sized_t_end(p)
    return Scenario(command=f"step:{number_text(round_down(step * 1e3))}mm",
                    t_end=f"{number_text(nice(length))} s")


def round_down(x, digits=2):
    """x rounded down to `digits` significant digits."""
    scale = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    return math.floor(x / scale + 1e-9) * scale


def nice(x):
    """The smallest 1-2-5 value >= x."""
    decade = 10.0 ** math.floor(math.log10(x))
    return float(next(k * decade for k in (1.0, 2.0, 5.0, 10.0) if k * decade >= x * (1 - 1e-12)))
