# expect: 2
# message: control characters are not allowed (byte 0x07)
# at: 12:18
# setup: printf 'description: ab\303\251c\007d\n' >> control_char.yaml
# A control character after a two-byte UTF-8 character: the column counts characters.
vtm: 1
name: control_char
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
