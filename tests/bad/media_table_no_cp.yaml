# expect: 2
# message: has no cp column
# where: media_table_no_cp.csv:2:1
vtm: 1
name: media_table_no_cp
media:
  coolant: {kind: liquid, table: media_table_no_cp.csv}
components:
  tank: {type: volume, medium: coolant, V: "2 L", T0: "80 degC", reference: true}
