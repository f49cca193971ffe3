"""Limit checks on control and state time histories."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class LimitReport:
    """One signal against its range; angles in degrees (the user edge)."""

    name: str
    min_deg: float
    max_deg: float
    peak_deg: float  # the value furthest outside (or nearest to) the range
    peak_pct: float  # peak as % of the range: 0 % = lower limit, 100 % = upper limit
    low_deg: float
    high_deg: float
    low_pct: float
    high_pct: float
    breached: bool
    first_breach_s: float | None
    back_inside_s: float | None

    def to_dict(self):
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in asdict(self).items()}


def pct(value, lo, hi):
    return (value - lo) / (hi - lo) * 100.0


def check_signal(name, t, values_rad, lo_rad, hi_rad) -> LimitReport:
    v = np.degrees(np.asarray(values_rad, dtype=float))
    ok = np.isfinite(v)
    t, v = np.asarray(t)[ok], v[ok]
    lo, hi = math.degrees(lo_rad), math.degrees(hi_rad)
    if v.size == 0:  # no solved point (Newton failed at once): nothing to judge
        nan = float("nan")
        return LimitReport(name, lo, hi, nan, nan, nan, nan, nan, nan, False, None, None)
    out = (v < lo - 1e-9) | (v > hi + 1e-9)
    first = back = None
    if out.any():
        i = int(np.argmax(out))
        first = float(t[i])
        after = np.nonzero(~out[i:])[0]
        back = float(t[i + after[0]]) if after.size else None
    vmin, vmax = float(v.min()), float(v.max())
    plo, phi_ = pct(vmin, lo, hi), pct(vmax, lo, hi)
    peak, ppk = (vmax, phi_) if phi_ - 50 >= 50 - plo else (vmin, plo)
    return LimitReport(name, lo, hi, peak, ppk, vmin, vmax, plo, phi_, bool(out.any()), first, back)


def check_limits(t, signals: dict, limits_rad: dict) -> list[LimitReport]:
    """Reports for every signal that has limits: signals and limits keyed by name, radians."""
    return [check_signal(n, t, signals[n], *limits_rad[n]) for n in limits_rad if n in signals]
