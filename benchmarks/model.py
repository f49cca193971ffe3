"""Model benchmarks: cost of one right-hand-side evaluation and of one trim.

Prints JSON lines:
  {"name": "rhs_eval", "aircraft": ..., "us_per_eval": <in a compiled loop>, "us_per_python_call": <rhs() from Python>}
  {"name": "trim", "aircraft": ..., "ms_per_trim": ...}
Run: python benchmarks/model.py [--aircraft lynx] [--dynamic-inflow]
"""
import argparse
import json
import time

import numpy as np
from numba import njit

from risp.aircraft import load_aircraft
from risp.core.layout import NX, NY
from risp.core.rhs import evaluate, rhs
from risp.trim import trim


@njit(cache=True)
def _loop(x, u, p, n):
    xd = np.empty(NX)
    y = np.empty(NY)
    acc = 0.0
    for i in range(n):
        x[0] += 1e-12  # defeat hoisting of a loop-invariant call
        evaluate(0.0, x, u, p, xd, y)
        acc += xd[0]
    return acc


def _best(fn, repeats=5):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--aircraft", default="lynx")
    ap.add_argument("--dynamic-inflow", action="store_true")
    args = ap.parse_args()
    ac = load_aircraft(args.aircraft, dynamic_inflow=args.dynamic_inflow)
    tr = trim(ac, 80.0)
    x, u, p = tr.state.copy(), tr.controls.copy(), np.array(ac.params)
    n = 200_000
    _loop(x.copy(), u, p, 10)  # compile / load from cache
    t_loop = _best(lambda: _loop(x.copy(), u, p, n))
    m = 20_000
    rhs(0.0, x, u, p)
    t_py = _best(lambda: [rhs(0.0, x, u, p) for _ in range(m)])
    print(json.dumps({"name": "rhs_eval", "aircraft": args.aircraft, "dynamic_inflow": args.dynamic_inflow,
                      "us_per_eval": round(t_loop / n * 1e6, 3),
                      "us_per_python_call": round(t_py / m * 1e6, 3)}))
    speeds = [0.0, 40.0, 80.0, 120.0, 160.0]
    for v in speeds:
        trim(ac, v)  # warm-up
    k = 3
    t_trim = _best(lambda: [trim(ac, v) for v in speeds for _ in range(k)], repeats=3)
    print(json.dumps({"name": "trim", "aircraft": args.aircraft, "dynamic_inflow": args.dynamic_inflow,
                      "ms_per_trim": round(t_trim / (len(speeds) * k) * 1e3, 3)}))


if __name__ == "__main__":
    main()
