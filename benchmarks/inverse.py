"""Inverse-simulation benchmark: JSON lines of wall time / real-time factor, and the oscillation table.

    python benchmarks/inverse.py > inverse.jsonl

Each case runs once first (numba compile and caches excluded), then the best of 3 is timed.
"""
import json
import time

from risp.aircraft import load_aircraft
from risp.inverse import DifferentiationMethod, IntegrationMethod, inverse_simulate
from risp.manoeuvres import HurdleHop, LateralRealignment, PopUp
from risp.units import kt_to_mps

CASES = {
    "inverse_popup_140kt": PopUp(kt_to_mps(140), 35, 5, constraint="heading"),
    "inverse_lateral_realignment_100kt": LateralRealignment(kt_to_mps(100), 40, 255, None, constraint="sideslip"),
    "inverse_hurdle_hop_80kt": HurdleHop(kt_to_mps(80), 15, 8, constraint="heading"),
}


def timed(a, m, method, repeat=3):
    inverse_simulate(a, m, method)  # warm-up
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = inverse_simulate(a, m, method)
        best = min(best, time.perf_counter() - t0)
    return r, best


def main():
    a = load_aircraft("lynx")
    for name, m in CASES.items():
        for method in (IntegrationMethod(time_step_s=0.02), DifferentiationMethod(time_step_s=0.02)):
            r, wall = timed(a, m, method)
            print(json.dumps({"name": name, "method": method.name, "time_step_s": method.time_step_s,
                              "manoeuvre_s": m.duration_s, "status": r.status, "wall_s": round(wall, 5),
                              "realtime_factor": round(m.duration_s / wall, 1)}), flush=True)
    m = HurdleHop(kt_to_mps(80), 10, 6)
    for dt in (0.01, 0.02, 0.05, 0.1):
        for outputs in ("velocity", "position"):
            r = inverse_simulate(a, m, IntegrationMethod(time_step_s=dt, outputs=outputs))
            osc = r.oscillation_metric()
            print(json.dumps({"name": "oscillation", "manoeuvre": "hurdle_hop_80kt_10m_6s", "time_step_s": dt,
                              "outputs": outputs, "status": r.status, "metric_deg": round(max(osc.values()), 4),
                              "per_control_deg": {k: round(v, 4) for k, v in osc.items()}}), flush=True)


if __name__ == "__main__":
    main()
