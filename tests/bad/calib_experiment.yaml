# A fixture (not a case): the experiment the calibrate_*.yaml cases fit, a block heated
# by 2 kW from 20 degC (G = 40 W/K, C = 50 kJ/K, rounded to 0.01 K).
vtm-experiment: 1
name: calib_fixture
data: {file: calib_measured.csv, time: {column: t_s, unit: s}}
measure:
  block.T: {column: T_C, unit: degC, sigma: "0.01 K"}
