# Paper Fig. 5: pop-up 34 m at 60 kt, 2 s horizon (speed 60 -> 55 kt and heading 0 -> 15 deg).
aircraft: lynx
manoeuvre: {type: pop-up, speed_kt: 60, height_m: 34, duration_s: 5}
constraint: heading
horizon_s: 2
modifiers:
  order: [speed, heading, constraint, geometry]
  speed: {deltas_kt: [-2.5, -5, -7.5, -10]}
  heading: {deltas_deg: [5, 10, 15, -5, -10, -15]}
  max_combination: 2
  budget: 60
