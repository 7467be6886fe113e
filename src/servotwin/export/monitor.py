"""export_monitor(): the on-board monitor of one actuator as C99 source.

The folder written holds
    monitor.h, monitor.c       the core's recurrence (src/servotwin/core), as Python runs it
    servotwin_monitor.h/.c     the state struct, stm_init() with this actuator's constants
                               baked in (exact: C99 hexadecimal floats) and the per-sample
                               stm_step(ComC, XJ, FR) -> residual [m] and alarm flags
    replay.c                   an example program replaying a CSV record
    Makefile                   cc -std=c99 -Wall -Wextra -Werror -pedantic
No heap, no mutable globals, no I/O in the monitor itself (replay.c does the I/O).
"""

import os
import tempfile
from importlib import resources
from pathlib import Path

from ..errors import OutputFileError, ParameterError
from ..monitoring.monitor import _CONST, Monitor

HEADER = """\
/* The servotwin monitor of one actuator ({label}), written by `servotwin export monitor`.
 * Its constants are baked in for samples every STM_DT seconds.
 *
 * Per sample: ComC [m] the position command, XJ [m] the measured surface position, FR [N]
 * the load (positive opposing positive XJ; 0 when not known). stm_step returns the
 * flags of the sample (STM_THRESHOLD, STM_CUSUM_HIGH, STM_CUSUM_LOW; STM_INVALID: the
 * sample was not finite and was refused, the state untouched) and writes the residual
 * XJ - prediction [m]. The whole state is the struct: no heap, no globals, no I/O. */
#ifndef SERVOTWIN_MONITOR_EXPORT_H
#define SERVOTWIN_MONITOR_EXPORT_H

#include "monitor.h"

#define STM_DT {dt} /* [s] */
#define STM_SIGMA {sigma} /* [m] the residual rms the detector is tuned for */
#define STM_THRESHOLD 1
#define STM_CUSUM_HIGH 2
#define STM_CUSUM_LOW 4
#define STM_INVALID ST_MONITOR_INVALID

typedef struct {{
    double s[ST_MONITOR_FIELDS]; /* constants, then the running state (monitor.h) */
}} stm_monitor;

/* Start: the constants of this actuator, the running state at rest (the first sample
 * starts the prediction at the static equilibrium of its command and load). */
void stm_init(stm_monitor *m);

/* One sample; returns its flags, *residual gets XJ - prediction [m]. */
int stm_step(stm_monitor *m, double ComC, double XJ, double FR, double *residual);

/* The flags raised since the start, and the sample index of the first alarm (-1: none). */
int stm_alarm(const stm_monitor *m);
long stm_first_alarm(const stm_monitor *m);

#endif
"""

SOURCE = """\
/* Written by `servotwin export monitor`: this actuator's constants (see the header),
 * each at its place in the state (monitor.h's layout). */
#include "servotwin_monitor.h"

#include <math.h>

void stm_init(stm_monitor *m)
{{
    double *s = m->s;
    int i;
    for (i = 0; i < ST_MONITOR_FIELDS; i++)
        s[i] = 0.0;
{assignments}
}}

int stm_step(stm_monitor *m, double ComC, double XJ, double FR, double *residual)
{{
    return st_monitor_update(m->s, ComC, XJ, -FR, residual);
}}

int stm_alarm(const stm_monitor *m) {{ return (int)m->s[MON_ALARM]; }}

long stm_first_alarm(const stm_monitor *m)
{{
    return m->s[MON_ALARM] != 0.0 ? (long)m->s[MON_FIRST] : -1;
}}
"""

MAKEFILE = """\
# The exported servotwin monitor and its example replay program.
CC ?= cc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Werror -pedantic

replay: replay.c servotwin_monitor.c monitor.c servotwin_monitor.h monitor.h
\t$(CC) $(CFLAGS) -o $@ replay.c servotwin_monitor.c monitor.c -lm
"""

FILES = ("servotwin_monitor.h", "servotwin_monitor.c", "monitor.h", "monitor.c", "replay.c",
         "Makefile")


def export_monitor(source, out, *, dt=None):
    """Write the C99 monitor of `source` into the folder `out` (created; it must not hold
    any of the files already). `source`: a servotwin Monitor, a Calibration or the path
    of a calibration TOML (dt: its records' unless given). Returns the folder."""
    mon = _monitor(source, dt)
    out = Path(out)
    clash = [name for name in FILES if (out / name).exists()]
    if clash:
        raise OutputFileError(f"out {str(out)!r}: already holds {', '.join(clash)}; give a "
                              "new folder")
    if out.exists() and not out.is_dir():
        raise OutputFileError(f"out {str(out)!r}: not a folder")
    if not out.parent.is_dir():
        raise OutputFileError(f"out {str(out)!r}: the folder {str(out.parent)!r} does not exist")
    texts = _texts(mon)
    out.mkdir(exist_ok=True)
    for name, text in texts.items():
        # Each file whole or not at all.
        fd, tmp = tempfile.mkstemp(dir=out, prefix=f".{name}.")
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, out / name)
    return out


def _monitor(source, dt):
    if isinstance(source, Monitor):
        if dt is not None and dt != source.dt:
            raise ParameterError(f"dt = {dt!r} s is not allowed: the monitor is built for "
                                 f"{source.dt!r} s; build it for the step you want")
        return source
    if isinstance(source, (str, os.PathLike)) or type(source).__name__ == "Calibration":
        return Monitor.from_calibration(source, dt)
    raise ParameterError(f"source: export_monitor takes a Monitor, a Calibration or a calibration "
                         f"file, not {type(source).__name__}")


def _c_double(x):
    """x exactly, as C99 reads it: a hexadecimal float, or INFINITY."""
    x = float(x)
    if x in (float("inf"), float("-inf")):
        return "INFINITY" if x > 0 else "-INFINITY"
    return x.hex()


def _texts(mon):
    state = mon.state()
    lines = [f"    s[{i}] = {_c_double(state[name])}; /* {name} = {state[name]!r} */"
             for i, name in enumerate(_CONST) if state[name] != 0.0]
    core = resources.files("servotwin") / "core"
    example = resources.files("servotwin.export") / "monitor_c" / "replay.c"
    label = f"{type(mon.msd).__name__} equivalent, M = {mon.msd.M:.6g} kg, Krel = " \
            f"{mon.msd.Krel:.6g} N/m, Cass = {mon.msd.Cass:.6g} N*s/m"
    return {"servotwin_monitor.h": HEADER.format(label=label, dt=float(mon.dt).hex(),
                                                 sigma=float(mon.sigma).hex()),
            "servotwin_monitor.c": SOURCE.format(assignments="\n".join(lines)),
            "monitor.h": (core / "monitor.h").read_text(),
            "monitor.c": (core / "monitor.c").read_text(),
            "replay.c": example.read_text(),
            "Makefile": MAKEFILE}

