"""Conventional inverse simulation: methods (strategies), results, limit checks."""
from .limits import LimitReport, check_limits  # noqa: F401
from .methods import DifferentiationMethod, IntegrationMethod, method_from_name  # noqa: F401
from .result import InverseResult  # noqa: F401
from .simulate import initial_trim, inverse_simulate  # noqa: F401
