# expect: 2
# message: component type 'ram_air' of intake is in plugin ram_air (
# message: add `plugins: [ram_air]` to the model
# at: 12:18
vtm: 1
name: no_plugins_line
media:
  air: {kind: ideal_gas, molar_mass: "28.97 g/mol", cp: "1006 J/(kg*K)"}
components:
  amb: {type: boundary, medium: air, p: "101325 Pa", T: "25 degC"}
  grille: {type: volume, medium: air, V: "0.1 m^3", p0: "101325 Pa", T0: "25 degC"}
  intake: {type: ram_air, from: amb, to: grille, speed: "90 km/h", CD: 0.6, c: 100, e: 2}
