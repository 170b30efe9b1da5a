# expect: 2
# message: no library medium 'water_glycol50'
# message: did you mean 'water_glycol_50'?
# at: 8:36
vtm: 1
name: media_unknown_library
media:
  coolant: {kind: liquid, library: water_glycol50}
components:
  tank: {type: volume, medium: coolant, V: "2 L", T0: "80 degC", reference: true}
