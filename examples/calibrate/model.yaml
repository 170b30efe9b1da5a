vtm: 1
name: bench_block
description: A heated block with a guess of its heat capacity and its heat leak, to be calibrated
  against a bench test (examples/calibrate.c, docs/guide.md "Calibration").
components:
  block:   {type: thermal_mass, C: "60 kJ/K", T0: "20 degC"}
  ambient: {type: fixed_temperature, T: "20 degC"}
  heater:  {type: heat_source, node: block, Q: "2 kW"}
  skin:    {type: conductor, a: block, b: ambient, G: "30 W/K"}
outputs:
  traces: {file: bench_block.csv, interval: "60 s", variables: [{var: block.T, unit: degC}]}
simulation: {start: 0, stop: "4000 s", rtol: 1e-8, atol: 1e-8}
