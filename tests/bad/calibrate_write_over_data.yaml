# expect: 2
# message: refusing to overwrite it
# command: calibrate
# args: calib_experiment.yaml --param skin.G --write calib_measured.csv
# after: grep -q "^t_s,T_C" calib_measured.csv
# after: test ! -s stdout.txt
# Refused before the fit: nothing is printed.
vtm: 1
name: calibrate_write_over_data
components:
  block:   {type: thermal_mass, C: "60 kJ/K", T0: "20 degC"}
  ambient: {type: fixed_temperature, T: "20 degC"}
  heater:  {type: heat_source, node: block, Q: "2 kW"}
  skin:    {type: conductor, a: block, b: ambient, G: "30 W/K"}
simulation: {stop: "1000 s"}
