"""Exceptions with one-line, user-facing messages. The CLI maps them to exit codes."""


class RispError(Exception):
    """Base class: message is one line, fit to print as is."""


class ConfigError(RispError):
    """An aircraft configuration is invalid (names the file and the field)."""


class SpecError(RispError):
    """A manoeuvre or sweep spec is invalid (names the file and the field)."""


class TrimError(RispError):
    """Trim did not converge; the message says why."""


class SimulationError(RispError):
    """Forward simulation failed (non-finite state, out of model validity)."""
