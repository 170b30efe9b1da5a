vtm: 1
name: racecar_cooling_outing2
description: >
  Outing 2 of seed 001 Fig. 13: 35 degC ambient, coolant and oil precooled to 80 degC, 10
  laps; everything else as model.yaml. Keep model.yaml's outputs apart with: vtm run
  models/racecar_cooling/outing2.yaml --out outing2.csv --energy outing2_energy.csv
include: [model.yaml]
components:
  tank: {T0: "80 degC"}
  jacket: {T0: "80 degC"}
  radout: {T0: "80 degC"}
  sump: {T0: "80 degC"}
  gallery: {T0: "80 degC"}
