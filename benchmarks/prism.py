"""PRISM on the paper's scenarios: wall time, inverse simulations, real-time factor (JSON lines).

Run: python benchmarks/prism.py   (a warm-up run first, so numba compilation is excluded)
"""
import json
import time

from risp.manoeuvres import example_path, load_spec
from risp.predictive import prism_from_spec

SCENARIOS = {
    "prism_fig4": "fig4_popup_140kt_prism",
    "prism_fig5": "fig5_popup_60kt_prism",
    "prism_fig7": "fig7_lateral_realignment_prism",
    "prism_fig9_obstacle_1s": "fig9_obstacle_1s",
    "prism_fig9_obstacle_2s": "fig9_obstacle_2s",
}


def main():
    prism_from_spec(load_spec(example_path("fig7_lateral_realignment_prism")))  # warm-up / compile
    for name, example in SCENARIOS.items():
        spec = load_spec(example_path(example))
        t0 = time.perf_counter()
        r = prism_from_spec(spec)
        wall = time.perf_counter() - t0
        print(json.dumps({"name": name, "manoeuvre_s": spec.duration_s, "wall_s": round(wall, 4),
                          "inverse_runs": r.inverse_runs, "realtime_factor": round(spec.duration_s / wall, 2),
                          "status": r.status, "strategy": r.strategy}))


if __name__ == "__main__":
    main()
