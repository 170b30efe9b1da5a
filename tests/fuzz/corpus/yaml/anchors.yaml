vtm: 1
name: anchors
components:
  a: &c {type: thermal_mass, C: "1 kJ/K", T0: "20 degC"}
  b: {<<: *c, C: "2 kJ/K"}
  c2: *c
  g: {type: conductor, a: a, b: b, G: "10 W/K"}
