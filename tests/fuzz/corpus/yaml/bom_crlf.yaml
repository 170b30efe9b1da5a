vtm: 1
name: crlf
components:
  a: {type: thermal_mass, C: "1 kJ/K", T0: "20 degC"}
