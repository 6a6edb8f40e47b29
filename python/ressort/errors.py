"""The exception tree of ressort. The compiled module raises these classes by name."""


class RessortError(Exception):
    """Base class of every ressort error."""


class ParameterError(RessortError, ValueError):
    """An argument, array, option or name is invalid; the message says which and what is valid."""


class StepError(RessortError):
    """A time step failed: a blow-up, a non-finite value, or an adaptive scheme that could not meet its tolerance."""


class ConvergenceError(StepError):
    """Implicit Euler's linear solve did not converge (iterations and residual in the message)."""


class SceneError(RessortError, ValueError):
    """A scene does not load. The message has one line per problem (``file:line:column: path: message``);
    ``.issues`` lists them as dicts with keys file, line, column, path, message."""

    issues: list


class BakeError(RessortError):
    """A bake directory cannot be created, continued or read (the message says which file and why)."""


class ExportError(RessortError):
    """An export cannot write its output: the message names the path and why (exists, no such folder,
    permission denied, a missing optional package)."""


class StabilityWarning(UserWarning):
    """A run is set up beyond its integrator's stable step: the stability advisor expects it to blow up."""
