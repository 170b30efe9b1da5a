vtm-experiment: 1
name: cmp
data: {file: cmp_data.csv, time: {column: t_s, unit: s}}
drive:
  load: {Q: {column: heater_W, unit: W}}
measure:
  block.T: {column: T_C, unit: degC, sigma: "0.2 K"}
initial:
  block.T0: {column: T_C, unit: degC}
window: {start: "10 s", stop: "90 s"}
