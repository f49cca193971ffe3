"""Trim, forward simulation and linearisation of the helicopter model."""
from .linearise import Linearisation, linearise  # noqa: F401
from .simulate import SimulationResult, simulate  # noqa: F401
from .trim import TrimResult, trim, trim_sweep  # noqa: F401
