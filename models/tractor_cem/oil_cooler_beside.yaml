vtm: 1
name: tractor_cem_oil_cooler_beside
description: >
  A layout question of docs/tractor_cem.md (section 5): the calibrated model with the oil
  cooler's air kept out of the radiator's (the oil cooler beside the radiator instead of in
  front of it); nothing else changed, nothing recalibrated.
include: [calibrated.yaml]
components:
  front_heat: {inputs: [cac.Q, fuel_cooler.Q, condenser_heat.y]}   # model.yaml adds oil_cooler.Q
