vtm: 1
name: racecar_cooling_lag
description: >
  Outing 3 with a first-order lag on the heat rejection (seed 001 sec. 4 proposes it; tau
  assumed, no transient data); everything else as model.yaml. Keep model.yaml's outputs
  apart with: vtm run models/racecar_cooling/lag.yaml --out lag.csv --energy
  lag_energy.csv
include: [model.yaml]
components:
  eng: {tau: "5 s"}
