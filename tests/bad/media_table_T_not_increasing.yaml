# expect: 2
# message: T values must increase strictly
# where: media_table_T_not_increasing.csv:5:1
vtm: 1
name: media_table_T_not_increasing
media:
  coolant: {kind: liquid, table: media_table_T_not_increasing.csv}
components:
  tank: {type: volume, medium: coolant, V: "2 L", T0: "80 degC", reference: true}
