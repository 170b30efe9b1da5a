vtm: 1
name: cycle
include: include_loop.yaml
components:
  a: {type: thermal_mass, C: "1 kJ/K", T0: "20 degC"}
