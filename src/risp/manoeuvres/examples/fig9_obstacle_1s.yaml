# Paper Fig. 9: pop-up 20 m at 120 kt; a 10 m tree seen at 1 s raises the target to 30 m.
aircraft: lynx
manoeuvre: {type: pop-up, speed_kt: 120, height_m: 20, duration_s: 5}
constraint: heading
horizon_s: 2
events:
  - {type: obstacle, time_s: 1, new_height_m: 30}
