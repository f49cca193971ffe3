# Hurdle-hop: up 15 m at mid-time and back down, 80 kt over 6 s.
aircraft: lynx
manoeuvre: {type: hurdle-hop, speed_kt: 80, height_m: 15, duration_s: 6}
constraint: heading
