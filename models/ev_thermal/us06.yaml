# ev_thermal on US06 (seed 003 Fig. 27): the model with the cycle swapped.
# cycles/us06.csv: US06 4 times over, from data/cycles/fastsim_us06.csv (NREL FASTSim
# 2.1.5, Apache-2.0; data/cycles/README.md), made by scripts/ev_cycles.
vtm: 1
name: ev_thermal_us06
include: [model.yaml]
inputs:
  cycle: {file: cycles/us06.csv, time: {column: time_s, unit: s},
          columns: {speed: {column: speed_kmh, unit: km/h}}, interpolation: linear}
simulation: {stop: "2400 s"}
