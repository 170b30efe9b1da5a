vtm: 1
name: racecar_cooling_outing1
description: >
  Outing 1 of seed 001 Fig. 13: 25 degC ambient, coolant and oil from 89 degC (no
  precooling), 10 laps; everything else as model.yaml. Keep model.yaml's outputs apart
  with: vtm run models/racecar_cooling/outing1.yaml --out outing1.csv --energy
  outing1_energy.csv
include: [model.yaml]
components:
  ambient: {input: "25 degC"}
  air1: {T0: "25 degC"}
  air2: {T0: "25 degC"}
