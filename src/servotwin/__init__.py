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

# Heavier tools (xarray, python-control, dask) load on first use, so that `import
# servotwin` and a single simulation start fast.
LAZY = {"simulate_batch": "batch", "linearise": "linear", "analyse_frequency": "freqresp",
        "validity_map": "validity", "response_metrics": "metrics",
        "Monitor": "monitor", "fit_msd": "identify", "fit_physical": "identify",
        "faults": None, "sweep": None}
_ALIASES = {"analyse_frequency": "analyse"}


def __getattr__(name):
    import importlib

    if name not in LAZY:
        raise AttributeError(f"module 'servotwin' has no attribute {name!r}")
    module = importlib.import_module(f".{LAZY[name] or name}", __name__)
    return module if LAZY[name] is None else getattr(module, _ALIASES.get(name, name))


__all__ = ["EHSA", "EMA", "MSD", "Comparison", "Equivalent", "InputFileError", "OutputFileError",
           "ParameterError", "Result", "ServotwinError", "SignalError", "StepSizeError",
           "StepSizeWarning", "UnitError", "chirp", "compare", "equivalent", "ramp", "simulate",
           "sine", "step", "table", *LAZY]
