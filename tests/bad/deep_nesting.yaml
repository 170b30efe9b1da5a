# expect: 2
# message: YAML nested deeper than 64 levels
# at: 13:77
# setup: python3 -c "print('description: ' + '[' * 1000000 + ']' * 1000000)" >> deep_nesting.yaml
# timeout: 10
# A million-deep flow sequence: refused at the 65th level after reading only that far
# (it took over 300 s through libyaml's document loader).
vtm: 1
name: deep_nesting
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
