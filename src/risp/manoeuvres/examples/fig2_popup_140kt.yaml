# Paper Fig. 2: conventional inverse simulation of a Lynx pop-up (collective breaches 3.3-4.2 s).
aircraft: lynx
manoeuvre: {type: pop-up, speed_kt: 140, height_m: 35, duration_s: 5}
constraint: heading
