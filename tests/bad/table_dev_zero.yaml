# expect: 2
# message: larger than 256 MiB
# at: 8:13
# A table file that never ends: read with the 256 MiB cap.
vtm: 1
name: table_dev_zero
tables:
  g: {file: /dev/zero}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
