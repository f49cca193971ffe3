"""Case runners: case_fn(case) -> record dict (kb_schema columns, optional 'timehistory' DataFrame).

`run_case` (inverse / PRISM) will be added here by the inverse/predictive work. `dummy_case`
is a deterministic stand-in with a small CPU load, for tests and benchmarks of the engine.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from risp.io.kb_schema import CONTROLS

# assumed control ranges (deg) for the percentages; the real runner takes them from the aircraft
_RANGES_DEG = {"theta0": (0.0, 20.0), "theta1s": (-10.0, 15.0), "theta1c": (-8.0, 8.0), "theta0tr": (-10.0, 20.0)}


def dummy_case(case) -> dict:
    """Fake pop-up-like control histories from speed/height/duration; raises on speed_kt <= 0.

    spec key `dummy_work` (default 1) scales the CPU load (about 10 ms per unit).
    """
    spec = case.spec_dict
    m = spec.get("manoeuvre", {})
    v = float(m.get("speed_kt", 100.0))
    h = float(m.get("height_m", 20.0))
    T = float(m.get("duration_s", 5.0))
    if v <= 0 or T <= 0:
        raise ValueError(f"speed_kt and duration_s must be positive (got {v}, {T})")
    dt = float(spec.get("time_step_s", 0.02))
    t = np.arange(int(round(T / dt)) + 1) * dt
    w = 2 * np.pi * t / T
    acc = h * (2 * np.pi / T) ** 2 / 2 * np.cos(w)  # z = h/2 (1 - cos w): climb acceleration
    u = {
        "theta0": 6.0 + 0.02 * (v - 80) ** 2 / 40 + 0.35 * acc,
        "theta1s": -2.0 + 0.05 * v + 0.15 * acc * np.sin(w),
        "theta1c": 0.5 * np.sin(w) * h / 20,
        "theta0tr": 8.0 - 0.03 * v + 0.1 * acc,
    }
    # stand-in for the Newton iterations: deterministic work on arrays of the history's size
    x = np.zeros_like(t)
    for _ in range(int(200 * float(spec.get("dummy_work", 1.0)))):
        x = x - 0.5 * (np.tanh(x) - np.tanh(u["theta0"] / 20))
    u["theta0"] = u["theta0"] + 1e-3 * x

    rec, breaches = {}, []
    for c in CONTROLS:
        lo, hi = _RANGES_DEG[c]
        y = u[c]
        rec[f"min_{c}_deg"], rec[f"max_{c}_deg"] = float(y.min()), float(y.max())
        rec[f"min_{c}_pct"] = float((y.min() - lo) / (hi - lo) * 100)
        rec[f"max_{c}_pct"] = float((y.max() - lo) / (hi - lo) * 100)
        out = np.flatnonzero((y < lo) | (y > hi))
        rec[f"first_breach_{c}_s"] = float(t[out[0]]) if out.size else None
        if out.size:
            breaches.append(c)
    rec["status"] = "limit-breached" if breaches else "converged"
    rec["reason"] = f"limits breached: {', '.join(breaches)}" if breaches else None
    rec["inverse_runs"] = 1
    rec["timehistory"] = pd.DataFrame({"t": t, **{f"{c}_deg": u[c] for c in CONTROLS}})
    return rec
