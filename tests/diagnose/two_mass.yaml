vtm: 1
name: two_mass
description: >
  Nominal model of the diagnose proofs (tests/diagnose.sh): a heated block inside a shell that
  loses heat to a stepped ambient. Heater power and ambient come from the drive data; the
  steps at different times let an input lag and a sensor lag be told apart.
inputs:
  load:
    file: two_mass_drive.csv
    time: {column: time, unit: s}
    columns: {Q: {column: Q_W, unit: W}, ambient: {column: Tamb_C, unit: degC}}
    interpolation: previous
components:
  block:   {type: thermal_mass, C: "40 kJ/K", T0: "20 degC"}
  shell:   {type: thermal_mass, C: "80 kJ/K", T0: "20 degC"}
  ambient: {type: fixed_temperature, T: load.ambient}
  heater:  {type: heat_source, node: block, Q: load.Q}
  gap:     {type: conductor, a: block, b: shell, G: "60 W/K"}
  skin:    {type: conductor, a: shell, b: ambient, G: "30 W/K"}
simulation: {start: 0, stop: "6000 s", rtol: 1e-8, atol: 1e-8}
