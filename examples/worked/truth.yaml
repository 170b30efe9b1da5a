vtm: 1
name: battery_bench_truth
description: >
  The truth behind the synthetic measured.csv (written by make_data; docs/worked_example.md):
  model.yaml with the module's real heat capacity and housing conductance, and the heater
  pads' lag that model.yaml lacks. vtm compare truth.yaml experiment.yaml gives the noise.
include: [model.yaml]
components:
  module: {C: "52 kJ/K"}
  skin: {G: "6.5 W/K"}
  heater_pads: {type: lag, input: bench.Q, tau: "180 s"}
  heater: {Q: heater_pads.y}
outputs:
  traces: {file: battery_bench_truth.csv, interval: "30 s", variables: [{var: plate.T, unit: degC}, {var: module.T, unit: degC}]}
