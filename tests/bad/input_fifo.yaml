# expect: 2
# message: has no data rows
# setup: mkfifo fifo.csv
# timeout: 20
# An input naming a FIFO nobody writes to: read as empty, not waited for.
vtm: 1
name: input_fifo
inputs:
  load: {file: fifo.csv, columns: {Q: {column: Q, unit: W}}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
