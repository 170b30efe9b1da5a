# expect: 2
# message: invalid leading UTF-8 octet (byte 0xFF)
# at: 12:18
# setup: printf 'description: "caf\377"\n' >> bad_utf8.yaml
# An invalid UTF-8 byte: reported where it is, not at 1:1.
vtm: 1
name: bad_utf8
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
