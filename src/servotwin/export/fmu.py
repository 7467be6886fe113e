"""export_fmu(): an FMU (FMI 2.0 or 3.0, model exchange and co-simulation in one archive)
of a full model or of its equivalent mass-spring-damper, for one parameter set.

The archive holds modelDescription.xml, the C sources (the core's model files, the FMI
glue, config.h with this set's values) so that `fmpy compile` or CMake rebuilds it for
another platform, and a binary for this platform compiled now with the system compiler.
"""

import hashlib
import os
import platform
import re
import tempfile
import uuid
import zipfile
from importlib import resources
from pathlib import Path

import numpy as np

from ..equivalence.derive import equivalent as equivalent_of
from ..errors import OutputFileError, ParameterError
from ..params import EHSA, EMA, MSD
from ..simulation import stepsize
from ..simulation.simulate import FULL_MODELS, fastest_modes, steps
from . import compiler, description
from .variables import VR_DX, indicators, kind_of, variables

CORE = {"ehsa": ("ehsa.c",), "ema": ("ema.c",), "msd": ("msd.c", "expm.c", "signal.c")}
GLUE = {2: "fmi2.c", 3: "fmi3.c"}
DEFAULT_DT = 1e-5  # [s] the core step when the step-size guard allows it (as st.simulate)
NAMES = {"ehsa": "EHSA full nonlinear model (paper Fig. 4)",
         "ema": "EMA full nonlinear model (paper Fig. 8)",
         "msd": "two-input mass-spring-damper (paper eqs. 1-3)"}


def export_fmu(p, path, *, fmi=2, equivalent=False, dt=None, stop_time=0.05):
    """Write an FMU of parameter set `p` (EHSA, EMA or MSD) to `path` (NAME.fmu).

    fmi: 2 or 3. equivalent: export the equivalent MSD of an EHSA or EMA set instead.
    dt: the full model's fixed core step [s] (default: 1e-5 s, or the step-size guard's
    accurate step if that is smaller). stop_time: the default experiment's end [s].
    Returns the path written. The file is written whole or not at all.
    """
    if not isinstance(p, (EHSA, EMA, MSD)):
        raise ParameterError(f"p: export_fmu takes an EHSA, EMA or MSD parameter set, not "
                             f"{type(p).__name__}")
    if fmi not in (2, 3):
        raise ParameterError(f"fmi = {fmi!r} is not allowed; use 2 or 3")
    path = Path(path)
    if path.suffix != ".fmu":
        raise OutputFileError(f"path {str(path)!r}: an FMU's file name ends in .fmu")
    if not path.parent.is_dir():
        raise OutputFileError(f"path {str(path)!r}: the folder {str(path.parent)!r} does not "
                              "exist")
    model = equivalent_of(p).msd if equivalent and not isinstance(p, MSD) else p
    h = 0.0 if isinstance(model, MSD) else core_step(model, dt)
    identifier = re.sub(r"\W", "_", path.stem)
    if not re.match(r"[A-Za-z_]", identifier):
        identifier = "fmu_" + identifier
    with tempfile.TemporaryDirectory() as tmp:
        archive = Path(tmp) / "fmu.zip"
        _build(model, fmi, identifier, h, stop_time, Path(tmp), archive)
        staged = path.with_name(f".{path.name}.{os.getpid()}.part")
        try:
            staged.write_bytes(archive.read_bytes())
            os.replace(staged, path)
        finally:
            staged.unlink(missing_ok=True)
    return path


def core_step(p, dt=None):
    """The full model's fixed step: `dt` if given (refused by the step-size guard when
    unstable, warned when coarse), else 1e-5 s or the guard's accurate step for the
    fastest mode, whichever is smaller."""
    modes = fastest_modes(FULL_MODELS[type(p)], p)
    if dt is not None:
        steps(1.0, dt)  # a positive, finite time
        stepsize.check(modes, dt, p.MODEL)
        return float(dt)
    fastest = float(np.max(np.abs(modes))) if len(modes) else 0.0
    return min(DEFAULT_DT, stepsize.ACCURATE / fastest) if fastest > 0 else DEFAULT_DT


def _build(p, fmi, identifier, h, stop_time, tmp, archive):
    vars_ = variables(p, h)
    events = indicators(p)
    sources = ["stfmu.c", GLUE[fmi], *CORE[p.MODEL]]
    files = {f"sources/{name}": text for name, text in _sources(p).items()}
    token = "{" + str(uuid.UUID(hashlib.md5(repr((fmi, p, h, identifier)).encode())
                                .hexdigest())) + "}"
    files["sources/config.h"] = _config(p, vars_, events, h, token)
    label = NAMES[p.MODEL]
    text = f"servotwin {p.MODEL.upper()}: {label}; inputs ComC, dComC, FR"
    files["modelDescription.xml"] = description.model_description(
        fmi, f"servotwin_{p.MODEL}", identifier, token, text, vars_, events, sources,
        h or 1e-5, stop_time)
    if fmi == 3:
        files["sources/buildDescription.xml"] = description.build_description(identifier,
                                                                               sources)
    src = tmp / "sources"
    src.mkdir()
    for name, body in files.items():
        if name.startswith("sources/"):
            (tmp / name).write_text(body)
    binary = tmp / f"{identifier}.so"
    compiler.shared_library([src / s for s in sources], src, binary)
    with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as z:
        for name, body in files.items():
            z.writestr(name, body)
        z.write(binary, f"binaries/{_platform(fmi)}/{identifier}.so")


def _platform(fmi):
    """The binaries/ folder of this platform (Linux only: .so)."""
    machine = platform.machine().lower()
    if fmi == 2:
        return "linux64" if machine in ("x86_64", "amd64", "aarch64") else "linux32"
    return f"{'x86_64' if machine == 'amd64' else machine}-linux"


def _sources(p):
    """The C sources: the FMI glue and the core's files for this model."""
    glue = resources.files("servotwin.export") / "c"
    core = resources.files("servotwin") / "core"
    out = {f.name: f.read_text() for f in glue.iterdir() if f.name.endswith((".c", ".h"))}
    for f in core.iterdir():
        if f.name.endswith(".h") or f.name in CORE[p.MODEL]:
            out[f.name] = f.read_text()
    return out


def _c_number(x):
    if x == float("inf"):
        return "INFINITY"
    if x == float("-inf"):
        return "-INFINITY"
    return repr(float(x))


def _config(p, vars_, events, h, token):
    start = ", ".join(_c_number(v) for v in p.to_array())
    nominals = ", ".join(_c_number(v.nominal) for v in vars_ if v.nominal is not None)
    nx = sum(1 for v in vars_ if v.vr >= VR_DX and v.derivative_of is not None)
    nout = sum(1 for v in vars_ if v.causality == "output")
    return (f"/* Written by servotwin's export_fmu: this FMU's model and parameter values. */\n"
            f"#ifndef SERVOTWIN_FMU_CONFIG_H\n#define SERVOTWIN_FMU_CONFIG_H\n\n"
            f"#include <math.h>\n\n"
            f"#define ST_FMU_MODEL {kind_of(p)}\n#define ST_FMU_NP {len(p.to_array())}\n"
            f"#define ST_FMU_NOUT {nout}\n#define ST_FMU_NX {nx}\n"
            f"#define ST_FMU_NZ {len(events)}\n#define ST_FMU_H {_c_number(h)}\n"
            f'#define ST_FMU_GUID "{token}"\n\n'
            f"#define ST_FMU_START {{{start}}}\n#define ST_FMU_NOMINALS {{{nominals}}}\n\n"
            f"#endif\n")
