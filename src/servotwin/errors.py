"""The errors servotwin raises for bad input.

Every error names what was wrong, the value given and what is allowed, in one line,
so that the command line can print it as it is and exit with status 2.
"""


class ServotwinError(ValueError):
    """Base of every input error servotwin raises on purpose."""


class ParameterError(ServotwinError):
    """An unknown parameter, or a value outside its physical range."""


class UnitError(ServotwinError):
    """A value whose unit is missing, unknown or of the wrong dimension."""


class SignalError(ServotwinError):
    """A command or load specification that cannot be read."""


class StepSizeError(ServotwinError):
    """A time step or duration that would make the simulation meaningless or unstable."""


class InputFileError(ServotwinError):
    """A missing, unreadable or malformed input file."""


class OutputFileError(ServotwinError):
    """An output path that cannot be written."""


class ResourceError(ServotwinError):
    """A request whose arrays would not fit the memory servotwin allows itself."""


class ResultError(ServotwinError):
    """A run whose results are not finite numbers: the inputs are beyond what the
    model can compute, and no such result is written or printed as a number."""


class DaskError(ServotwinError):
    """A Dask scheduler that cannot be reached, or workers that are gone."""
