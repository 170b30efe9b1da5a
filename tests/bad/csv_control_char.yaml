# expect: 2
# message: a control character (byte 0x1b): a CSV file holds text
# where: esc.csv:1:7
# setup: printf 'time,Q\033[2J\n0,10\n10,0\n' > esc.csv
# A control character in a CSV header was accepted and echoed raw into the "no column"
# message (an ESC sequence there clears the user's terminal).
vtm: 1
name: csv_control_char
inputs:
  load: {file: esc.csv, columns: {Q: {column: Q, unit: W}}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC", heat: load.Q}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "10 s"}
