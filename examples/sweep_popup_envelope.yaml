# Lynx pop-up envelope: 5 s pop-ups, 40-160 kt by 10-60 m (13 x 6 = 78 cases), heading constraint.
#   risp sweep examples/sweep_popup_envelope.yaml --out out/popup-inverse
#   risp sweep examples/sweep_popup_envelope.yaml --out out/popup-prism --method prism
#   risp plot-sweep out/popup-inverse out/popup-prism --out out/popup_envelope.png
# horizon_s and modifiers are used by PRISM only (the Fig. 4 settings); the conventional cases
# ignore them. Cases that cannot be built (climb rate reaching the flight speed, eq. 9, e.g.
# 60 m at 40 kt) are recorded as errors and shown grey.
base:
  aircraft: lynx
  manoeuvre: {type: pop-up, speed_kt: 100, height_m: 20, duration_s: 5}
  constraint: heading
  time_step_s: 0.02
  horizon_s: 2.5
  modifiers:
    order: [speed, heading, constraint, geometry]
    speed: {deltas_kt: [-2.5, -5, -7.5, -10]}
    heading: {deltas_deg: [5, 10, 15, -5, -10, -15]}
    max_combination: 2
    budget: 60
method: inverse
grid:
  manoeuvre.speed_kt: {start: 40, stop: 160, step: 10}
  manoeuvre.height_m: {start: 10, stop: 60, step: 10}
