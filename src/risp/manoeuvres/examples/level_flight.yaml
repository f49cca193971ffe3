# Steady level flight at 80 kt for 5 s (a trim check for the inverse solver).
aircraft: lynx
manoeuvre: {type: level-flight, speed_kt: 80, duration_s: 5}
constraint: heading
