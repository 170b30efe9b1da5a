# expect: 2
# message: algebraic loop: g.y -> skin.Q -> g.y
# at: 9:3
vtm: 1
name: loop_through_boundary
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: g.y}
  g: {type: sum, inputs: [skin.Q, "300 K"]}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
