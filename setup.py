"""The C core (src/servotwin/core) as one shared library, servotwin._core, loaded by
servotwin.models.core with ctypes. Everything else is in pyproject.toml."""

from pathlib import Path

from setuptools import Extension, setup

CORE = Path("src/servotwin/core")

# C11, libc and libm only, threads by pthreads. No -march: the build runs on any
# processor of its architecture. -ffp-contract=off keeps a*b + c two roundings on every
# compiler and flag set, so that a run gives the same numbers alone and in a batch;
# -fno-math-errno lets sqrt be one instruction (errno is never read).
setup(ext_modules=[Extension(
    "servotwin._core",
    sources=sorted(str(p) for p in CORE.glob("*.c")),
    depends=sorted(str(p) for p in CORE.glob("*.h")),
    extra_compile_args=["-std=c11", "-O3", "-ffp-contract=off", "-fno-math-errno",
                        "-pthread", "-Wall", "-Wextra", "-Wno-unused-parameter"],
    extra_link_args=["-pthread"],
    libraries=["m"],
)])
