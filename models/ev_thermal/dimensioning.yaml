# ev_thermal on the dimensioning cycle (seed 003 section 5, Fig. 19: its cycle is
# confidential; cycles/dimensioning.csv is our stand-in, made by scripts/ev_cycles).
vtm: 1
name: ev_thermal_dimensioning
include: [model.yaml]
inputs:
  cycle: {file: cycles/dimensioning.csv, time: {column: time_s, unit: s},
          columns: {speed: {column: speed_kmh, unit: km/h}}, interpolation: linear}
simulation: {stop: "4200 s"}  # past SOC 0.15 (the study finds where it crosses)
