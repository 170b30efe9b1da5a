vtm-experiment: 1
name: bench_test
data: {file: measured.csv, time: {column: t_s, unit: s}}
measure:
  block.T: {column: T_block_C, unit: degC, sigma: "0.1 K"}
