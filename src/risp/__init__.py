"""risp: Rotorcraft Inverse Simulation Package.

Layers (see docs/architecture.md):
  core/        numba-compiled SI/radian numerics: model right-hand side, integrators, inverse step loops
  aircraft/    aircraft data files (YAML) and their schema; packing into the core's parameter vector
  trim/        trim, forward simulation wrappers and linearisation
  manoeuvres/  mathematically defined manoeuvres and re-planning from a decision point
  inverse/     conventional inverse simulation (integration and differentiation methods)
  predictive/  PRISM: receding horizon, decision tree, a priori knowledge base
  sweep/       batch sweeps (process pool or Dask)
  io/          result files
  plots/       figures in the paper's layout
  cli/         the `risp` command
"""

__version__ = "0.1.0"
