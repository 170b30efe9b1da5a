# expect: 2
# message: larger than 256 MiB
# at: 7:10
# An include of an endless file (it grew past 10 GB): read with the 256 MiB cap.
vtm: 1
name: include_dev_zero
include: /dev/zero
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
