"""Where the modules of the flat layout went. `import servotwin.monitor` or
`from servotwin.calibrate import calibrate`, as user code wrote them before the stages
became subpackages, still work: the old name gives the module at its new place, with a
DeprecationWarning naming it. (`servotwin.equivalence` is its package, which offers the
same names; `servotwin.cli`, the command line's package.) `servotwin.simulate` and
`servotwin.compare` were modules and are the functions of those names: importing the old
modules leaves the functions in place (the package keeps its attributes)."""

import importlib
import importlib.abc
import importlib.util
import sys
import types
import warnings

MOVED = {
    "numbers": "base.numbers", "units": "base.units", "memory": "base.memory",
    "interrupt": "base.interrupt", "files": "base.files", "readers": "base.readers",
    "csvfile": "base.csvfile", "records": "base.records", "plots": "base.plots",
    "summary": "base.summary", "signals": "models.signals",
    "simulate": "simulation.simulate", "results": "simulation.results",
    "initial": "simulation.initial", "stepsize": "simulation.stepsize",
    "batch": "simulation.batch", "linear": "analysis.linear", "checks": "analysis.checks",
    "metrics": "analysis.metrics", "compare": "analysis.compare",
    "freqresp": "analysis.freqresp", "design": "analysis.design",
    "validity": "analysis.validity", "paper": "analysis.paper", "sweep": "analysis.sweep",
    "monitor": "monitoring.monitor", "calibrate": "monitoring.calibrate",
    "identify": "monitoring.identify", "faults": "monitoring.faults",
    "evaluate": "monitoring.evaluate", "health": "monitoring.health",
    "prognostics": "monitoring.prognostics", "cli_common": "cli.common",
    "cli_analysis": "cli.analysis", "cli_monitor": "cli.monitor", "cli_sweep": "cli.sweep",
    "cli_export": "cli.export",
}


class _OldNames(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds servotwin.OLD and loads it as the module now at servotwin.NEW."""

    def find_spec(self, fullname, path=None, target=None):
        old = fullname.removeprefix(f"{__package__}.")
        if old == fullname or old not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec):
        new = f"{__package__}.{MOVED[spec.name.rpartition('.')[2]]}"
        warnings.warn(f"{spec.name} is now {new}: import it from there", DeprecationWarning,
                      stacklevel=2)
        module = importlib.import_module(new)
        self._spec = module.__spec__  # the import system sets the old name's over it
        return module

    def exec_module(self, module):
        module.__spec__ = self._spec


class _Package(types.ModuleType):
    """The servotwin package, whose functions named as old modules stay functions: the
    import system binds a submodule it loads on its package, and would bind the module
    `servotwin.simulate` over the function `simulate`."""

    def __setattr__(self, name, value):
        if name in MOVED and isinstance(value, types.ModuleType) and \
                callable(self.__dict__.get(name)):
            return
        super().__setattr__(name, value)


def install():
    """Let the old names import (once per interpreter)."""
    sys.modules[__package__].__class__ = _Package
    if not any(isinstance(f, _OldNames) for f in sys.meta_path):
        sys.meta_path.append(_OldNames())
