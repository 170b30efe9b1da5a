# expect: 2
# message: library medium air is an ideal gas, not a liquid
# at: 7:36
vtm: 1
name: media_library_kind
media:
  coolant: {kind: liquid, library: air}
components:
  tank: {type: volume, medium: coolant, V: "2 L", T0: "80 degC", reference: true}
