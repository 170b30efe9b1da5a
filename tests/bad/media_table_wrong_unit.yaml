# expect: 2
# message: does not measure a specific heat
# where: media_table_wrong_unit.csv:2:2
vtm: 1
name: media_table_wrong_unit
media:
  coolant: {kind: liquid, table: media_table_wrong_unit.csv}
components:
  tank: {type: volume, medium: coolant, V: "2 L", T0: "80 degC", reference: true}
