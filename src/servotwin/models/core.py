"""The compiled C core (src/servotwin/core: components, rk4, msd, ehsa, ema, batch,
monitor), built by `pip install .` into the shared library servotwin._core and loaded
here with ctypes: one call per run or per batch, no Python per time step.

A foreign call through ctypes releases the GIL, so Dask's worker threads keep stepping
side by side; the batch functions start their own threads (`threads`) besides.
Arrays go in as the address of their first element: the callers pass C-contiguous
float64 arrays (int64 for the limit counters), which `address` checks.
"""

import ctypes
import importlib.machinery
import os
from pathlib import Path

import numpy as np

_HERE = Path(__file__).resolve().parent.parent


def _load():
    # SERVOTWIN_CORE: another build of the core to load (tools/mutate_c.py's mutants)
    if os.environ.get("SERVOTWIN_CORE"):
        return ctypes.CDLL(os.environ["SERVOTWIN_CORE"])
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        path = _HERE / f"_core{suffix}"
        if path.exists():
            return ctypes.CDLL(str(path))
    raise ImportError(f"servotwin's compiled core (_core*.so) is not in {_HERE}: install "
                      "servotwin with `pip install .` (it builds the C core with the "
                      "system's C compiler)")


lib = _load()
_P, _L, _D, _I = ctypes.c_void_p, ctypes.c_long, ctypes.c_double, ctypes.c_int
_SIGNATURES = {
    "st_expm": (_I, _P, _P),
    "st_msd_discretise": (_P, _P, _D, _P, _P, _P),
    "st_msd_steps": (_P, _D, _L, _P, _P, _D, _D, _P),
    "st_msd_simulate": (_P, _D, _L, _L, _P, _I, _P, _I, _D, _D, _P),
    "st_msd_coefficients": (_L, _P, _P, _P, _P, _P, _D, _P, _I),
    "st_msd_batch": (_L, _P, _D, _L, _L, _P, _P, _L, _L, _P, _P, _P, _I),
    "st_full_batch": (_I, _L, _P, _P, _P, _D, _L, _L, _P, _P, _P, _L, _L, _P, _P, _P, _P,
                      _I),
    "st_ehsa_rates": (_P, _P, _P, _I, _D, _P),
    "st_ehsa_run": (_P, _P, _D, _L, _P, _P, _P, _L, _P, _P),
    "st_ema_rates": (_P, _P, _P, _I, _D, _P),
    "st_ema_run": (_P, _P, _D, _L, _P, _P, _P, _L, _P, _P),
    "st_monitor_update": (_P, _D, _D, _D, _P),
    "st_monitor_hold": (_P,),
    "st_monitor_replay": (_P, _L, _P, _P, _P, _P, _P),
    "st_monitor_first_bad": (_L, _P, _P, _P),
    "st_monitor_activity": (_L, _P, _D, _D, _P, _P),
    "st_monitor_features": (_L, _P, _P, _P),
}
_RETURNS = {"st_monitor_update": ctypes.c_int, "st_monitor_first_bad": ctypes.c_long,
            "st_msd_simulate": ctypes.c_int}
for _name, _args in _SIGNATURES.items():
    getattr(lib, _name).argtypes = _args
    getattr(lib, _name).restype = _RETURNS.get(_name)

SLOTS = 12  # rk4.h ST_SLOTS: the rates, the algebraic signals, the active force last
ACTIVE = 11


def address(a, dtype=np.float64):
    """The address of a C-contiguous array of `dtype` (a view, never a copy)."""
    if a.dtype != dtype or not a.flags.c_contiguous:
        raise TypeError(f"the C core takes C-contiguous {np.dtype(dtype).name} arrays, "
                        f"not {a.dtype} with strides {a.strides}")
    return a.ctypes.data


def layout(name):
    """The parameter names (switches with their choices) the core's model `name` reads,
    in its order, as its header gives them."""
    first = ctypes.c_char.in_dll(lib, f"st_{name}_layout")
    return ctypes.string_at(ctypes.addressof(first)).decode().split()


def check_layout(name, cls):
    """Refuse to run a model whose parameter set and C core disagree (one rebuilt
    without the other): the kernels read the parameters by position."""
    ours = [n if cls.spec(n).choices is None
            else f"{n}({','.join(str(c) for c in cls.spec(n).choices)})" for n in cls.names()]
    if ours != layout(name):
        raise ImportError(f"servotwin's C core reads the {name.upper()} parameters as "
                          f"{' '.join(layout(name))}, the package has {' '.join(ours)}: "
                          "reinstall servotwin (`pip install .`) to rebuild the core")


def check_fields(name, fields):
    """Refuse a state array whose layout (field names in order) the core reads
    differently."""
    if list(fields) != layout(name):
        raise ImportError(f"servotwin's C core lays out the {name} state as "
                          f"{' '.join(layout(name))}, the package as {' '.join(fields)}: "
                          "reinstall servotwin (`pip install .`) to rebuild the core")


def threads(parallel):
    """Threads for a batch: the cores this process may use, or one."""
    if not parallel:
        return 1
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1
