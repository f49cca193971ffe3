# Paper Fig. 7: lateral realignment 40 m over 255 m at 100 kt, zero sideslip, 2 s horizon
# (offset reduced to 30 m). Duration = distance / speed = 4.96 s.
aircraft: lynx
manoeuvre: {type: lateral-realignment, speed_kt: 100, offset_m: 40, distance_m: 255}
constraint: sideslip
horizon_s: 2
modifiers:
  order: [speed, geometry, heading, constraint]
  geometry: {height_factors: [], offset_factors: [0.875, 0.75, 0.625]}
  max_combination: 2
  budget: 60
