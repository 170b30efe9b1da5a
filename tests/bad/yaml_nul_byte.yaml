# expect: 2
# message: (byte 0x00)
# at: 12:16
# setup: printf 'description: ab\000c\n' >> yaml_nul_byte.yaml
# A NUL byte in the model file.
vtm: 1
name: yaml_nul_byte
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
