"""servotwin: flight-control servo actuators (EHSA, EMA), their full nonlinear models
and the equivalent two-input mass-spring-damper of the paper."""

__version__ = "0.1.0"

from .compare import Comparison, compare  # noqa: E402
from .equivalence import Equivalent, equivalent  # noqa: E402
from .errors import (InputFileError, OutputFileError, ParameterError,  # noqa: E402
                     ServotwinError, SignalError, StepSizeError, UnitError)
from .params import EHSA, EMA, MSD  # noqa: E402
from .results import Result  # noqa: E402
from .signals import chirp, ramp, sine, step, table  # noqa: E402
from .simulate import simulate  # noqa: E402
from .stepsize import StepSizeWarning  # noqa: E402

__all__ = ["EHSA", "EMA", "MSD", "Comparison", "Equivalent", "InputFileError", "OutputFileError",
           "ParameterError", "Result", "ServotwinError", "SignalError", "StepSizeError",
           "StepSizeWarning", "UnitError", "chirp", "compare", "equivalent", "ramp", "simulate",
           "sine", "step", "table"]
