# Paper Fig. 4: the Fig. 2 pop-up under PRISM with a 2.5 s horizon (speed reduced by 2.5 kt).
aircraft: lynx
manoeuvre: {type: pop-up, speed_kt: 140, height_m: 35, duration_s: 5}
constraint: heading
horizon_s: 2.5
modifiers:
  order: [speed, heading, constraint, geometry]
  speed: {deltas_kt: [-2.5, -5, -7.5, -10]}
  heading: {deltas_deg: [5, 10, 15, -5, -10, -15]}
  max_combination: 2
  budget: 60
