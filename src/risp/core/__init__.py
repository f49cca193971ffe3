"""Numerical core: plain floats and arrays, SI units and radians, numba-compiled."""
