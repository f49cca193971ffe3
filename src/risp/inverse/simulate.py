"""Conventional inverse simulation of a manoeuvre from trimmed flight."""
from __future__ import annotations

import math

import numpy as np

from ..aircraft.load import Aircraft
from ..core import inverse as core
from ..core.layout import CONTROL_NAMES, S
from ..trim.trim import TrimCondition, trim_condition
from .methods import IntegrationMethod
from .result import InverseResult


def initial_trim(aircraft: Aircraft, desired):
    """Trim at the desired trajectory's initial condition: speed, flight path, heading or sideslip."""
    v0 = desired.vel[0]
    speed = float(np.linalg.norm(v0))
    climb = math.atan2(-v0[2], math.hypot(v0[0], v0[1])) if speed > 0.5 else 0.0
    track = math.atan2(v0[1], v0[0]) if math.hypot(v0[0], v0[1]) > 0.5 else 0.0
    heading = desired.constraint == "heading"
    cond = TrimCondition(speed, climb, float(desired.psi_dot[0]) if heading else 0.0,
                         0.0 if heading else float(desired.beta[0]), aircraft.altitude_m, track_fixed=heading)
    tr = trim_condition(aircraft, cond)
    x0 = tr.state.copy()
    # rotate so that the trimmed track is the trajectory's: heading = track - (track rel. heading)
    from ..trim.trim import _track_of

    x0[S.psi] = (float(desired.psi[0]) if heading else track - _track_of(tr))
    x0[S.xe:S.ze + 1] = desired.pos[0]
    return tr, x0, tr.controls.copy()


def _status(raw, t, method, limits_rad, controls_report):
    if raw.code != core.OK:
        k = raw.fail_index
        what = "Newton-Raphson did not converge" if raw.code == core.NEWTON_FAILED else "the model failed"
        return "diverged", (f"{what} at t = {t[min(k + 1, len(t) - 1)]:.2f} s (step {k}, {method}): "
                            f"the manoeuvre demands more than the aircraft model can deliver there")
    breached = [r for r in controls_report if r.breached]
    if breached:
        first = min(breached, key=lambda r: r.first_breach_s)
        return "limit-breached", (f"{first.name} leaves its range at {first.first_breach_s:.2f} s "
                                  f"(peak {first.peak_deg:.2f} deg, {first.peak_pct:.0f} % of range)"
                                  + (f"; {len(breached) - 1} more signal(s) breach" if len(breached) > 1 else ""))
    return "converged", "converged within all limits"


def inverse_simulate(aircraft: Aircraft, manoeuvre, method=None, *, limits_rad: dict | None = None,
                     desired=None, initial=None) -> InverseResult:
    """Inverse simulation of a manoeuvre; the method is a strategy object (IntegrationMethod, ...).

    limits_rad: control (and state) ranges to check, name -> (min, max) rad; default the
    aircraft's control ranges. initial: optional (x0, u0) to start from instead of trim.
    """
    method = method or IntegrationMethod()
    desired = desired if desired is not None else manoeuvre.sample(method.time_step_s)
    if initial is None:
        _, x0, u0 = initial_trim(aircraft, desired)
    else:
        x0, u0 = initial
    raw = method.solve(aircraft.params, desired, x0, u0)
    if limits_rad is None:
        lim = aircraft.limits_rad()
        limits_rad = {n: tuple(lim[i]) for i, n in enumerate(CONTROL_NAMES)}
    res = InverseResult(desired.t, raw.controls, raw.states, desired, raw.iterations, raw.residual,
                        "converged", "", method.name, aircraft.name, dict(limits_rad), raw.hold,
                        params=aircraft.params)
    res.status, res.reason = _status(raw, desired.t, method.name, limits_rad, res.limit_report())
    return res
