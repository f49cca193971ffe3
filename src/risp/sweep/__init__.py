"""Batch sweeps: expand a sweep file into cases, run them (process pool or Dask), store results."""
from risp.sweep.runner import SchedulerError, SweepError, SweepReport, run_sweep
from risp.sweep.spec import Case, Sweep, SweepSpec, load_sweep, sweep_from_dict
from risp.sweep.store import SweepStore, read_results, read_timehistory

__all__ = ["Case", "Sweep", "SweepSpec", "load_sweep", "sweep_from_dict", "run_sweep", "SweepReport",
           "SchedulerError", "SweepError", "SweepStore", "read_results", "read_timehistory"]
