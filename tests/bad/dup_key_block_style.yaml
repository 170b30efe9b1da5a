# expect: 2
# message: duplicate key 'G' (first at 15:5)
# at: 16:5
# A duplicate key in block style, two levels down.
vtm: 1
name: dup_key_block_style
components:
  block:
    type: thermal_mass
    C: 50 kJ/K
    T0: 20 degC
  amb: {type: fixed_temperature, T: "20 degC"}
  skin:
    type: conductor
    G: 40 W/K
    G: -40 W/K
    a: block
    b: amb
