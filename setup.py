"""The C core (src/servotwin/core) as one shared library, servotwin._core, loaded by
servotwin.models.core with ctypes. Everything else is in pyproject.toml."""

from pathlib import Path

from setuptools import Extension, setup

CORE = Path("src/servotwin/core")

# C11, libc and libm only, threads by pthreads. No -march: the build runs on any
# processor of its architecture. -ffp-contract=off keeps a*b + c two roundings on every
# compiler and flag set, so that a run gives the same numbers alone and in a batch;
# -fno-math-errno lets sqrt be one instruction (errno is never read); -ftrapping-math
# (gcc's default, not clang's) keeps the kernels' branches that skip a zero term as
# branches: clang made them selects, which wait on the term (EHSA 1e5 steps 8.6 ms
# with clang against 5.5 ms; gcc 4.0 ms).
setup(ext_modules=[Extension(
    "servotwin._core",
    sources=sorted(str(p) for p in CORE.glob("*.c")),
    depends=sorted(str(p) for p in CORE.glob("*.h")),
    extra_compile_args=["-std=c11", "-O3", "-ffp-contract=off", "-fno-math-errno",
                        "-ftrapping-math",
                        "-pthread", "-Wall", "-Wextra", "-Wno-unused-parameter"],
    extra_link_args=["-pthread"],
    libraries=["m"],
)])
