vtm: 1
name: racecar_cooling_radiator_minus15
description: >
  Outing 3 with radiator cores 15 % smaller (seed 001 sec. 5): Gc and the air flow through
  each core scale with its face area; everything else as model.yaml. Keep model.yaml's
  outputs apart with: vtm run models/racecar_cooling/radiator_minus15.yaml --out
  radiator_minus15.csv --energy radiator_minus15_energy.csv
include: [model.yaml]
components:
  radiator_scale: {k: 0.85}
