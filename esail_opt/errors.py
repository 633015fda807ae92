"""The exception family of esail_opt.

Every error raised on purpose by esail_opt derives from :class:`EsailError`. Each message names the
parameter, field or file at fault, the offending value and what is allowed.
"""


class EsailError(Exception):
    """Base class of every error esail_opt raises on purpose."""


class PhysicalRangeError(EsailError, ValueError):
    """A numeric input lies outside its physical range (also a ``ValueError``)."""


class ProblemError(EsailError, ValueError):
    """A problem definition (file or object) is malformed."""


class SolveError(EsailError, RuntimeError):
    """The optimizer did not converge; carries the solver status."""


class PlanError(EsailError, ValueError):
    """A navigation plan is malformed or inconsistent."""


class DataError(EsailError, ValueError):
    """Input data (solar wind files, ephemerides) are missing or corrupt."""
