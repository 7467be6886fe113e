"""servotwin: flight-control servo actuators (EHSA, EMA), their full nonlinear models
and the equivalent two-input mass-spring-damper of the paper."""

__version__ = "0.1.0"

from ._moved import install as _install_old_names
from .analysis.compare import Comparison, compare
from .equivalence.derive import Equivalent, equivalent
from .errors import (
    InputFileError,
    OutputFileError,
    ParameterError,
    ServotwinError,
    SignalError,
    StepSizeError,
    UnitError,
)
from .models.signals import chirp, ramp, sine, step, table
from .params import EHSA, EMA, MSD
from .simulation.results import Result
from .simulation.simulate import simulate
from .simulation.stepsize import StepSizeWarning, UnstableLoopWarning

_install_old_names()

# Heavier tools (xarray, python-control, dask) load on first use, so that `import
# servotwin` and a single simulation start fast.
LAZY = {"simulate_batch": "simulation.batch", "linearise": "analysis.linear",
        "analyse_frequency": "analysis.freqresp", "validity_map": "analysis.validity",
        "metrics_of": "analysis.metrics", "Monitor": "monitoring.monitor",
        "fit_msd": "monitoring.identify", "fit_physical": "monitoring.identify",
        "export_fmu": "export", "export_monitor": "export"}
MODULES = {"faults": "monitoring.faults", "sweep": "analysis.sweep",  # offered as modules
           "signals": "models.signals"}
_ALIASES = {"analyse_frequency": "analyse", "metrics_of": "of_result"}


def __getattr__(name):
    import importlib

    if name in MODULES:
        return importlib.import_module(f".{MODULES[name]}", __name__)
    if name not in LAZY:
        raise AttributeError(f"module 'servotwin' has no attribute {name!r}")
    module = importlib.import_module(f".{LAZY[name]}", __name__)
    return getattr(module, _ALIASES.get(name, name))


__all__ = [
    "EHSA",
    "EMA",
    "MSD",
    "Comparison",
    "Equivalent",
    "InputFileError",
    "Monitor",
    "OutputFileError",
    "ParameterError",
    "Result",
    "ServotwinError",
    "SignalError",
    "StepSizeError",
    "StepSizeWarning",
    "UnitError",
    "UnstableLoopWarning",
    "analyse_frequency",
    "chirp",
    "compare",
    "equivalent",
    "export_fmu",
    "export_monitor",
    "faults",
    "fit_msd",
    "fit_physical",
    "linearise",
    "metrics_of",
    "ramp",
    "simulate",
    "simulate_batch",
    "sine",
    "step",
    "sweep",
    "table",
    "validity_map",
]
