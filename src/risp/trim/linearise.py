"""Linearisation by central differences about a trim point."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.layout import CONTROL_NAMES, STATE_NAMES, S
from ..core.params import P
from ..core.rhs import rhs
from .trim import TrimResult


@dataclass
class Linearisation:
    """xdot ~ A dx + B du, SI units and radians, with state and input names."""

    A: np.ndarray
    B: np.ndarray
    states: tuple
    inputs: tuple

    def eigenvalues(self):
        return np.linalg.eigvals(self.A)

    def to_dict(self):
        return {"states": list(self.states), "inputs": list(self.inputs),
                "A": self.A.tolist(), "B": self.B.tolist()}


def _active_states(p) -> list[int]:
    """States that carry dynamics for this configuration (inactive ones have zero rows)."""
    idx = [s.value for s in S if s not in (S.omega, S.lam0, S.lam1s, S.lam1c, S.qe, S.xgov)]
    if p[P.hold_omega] < 0.5:
        idx += [S.omega, S.qe, S.xgov]
    if p[P.dyn_inflow] > 0.5:
        idx += [S.lam0, S.lam1s, S.lam1c]
    return idx


def linearise(tr: TrimResult, *, rel_step: float = 1e-6) -> Linearisation:
    """A and B by central differences of the model right-hand side at a trim point."""
    p = tr.params
    x0, u0 = tr.state, tr.controls
    idx = _active_states(p)
    n, m = len(idx), len(u0)
    A = np.empty((n, n))
    B = np.empty((n, m))
    for j, sj in enumerate(idx):
        h = rel_step * max(1.0, abs(x0[sj]))
        xp, xm = x0.copy(), x0.copy()
        xp[sj] += h
        xm[sj] -= h
        A[:, j] = (rhs(0.0, xp, u0, p)[idx] - rhs(0.0, xm, u0, p)[idx]) / (2 * h)
    for j in range(m):
        h = rel_step
        up, um = u0.copy(), u0.copy()
        up[j] += h
        um[j] -= h
        B[:, j] = (rhs(0.0, x0, up, p)[idx] - rhs(0.0, x0, um, p)[idx]) / (2 * h)
    return Linearisation(A, B, tuple(STATE_NAMES[i] for i in idx), CONTROL_NAMES)
