# expect: 3
# message: calibrate: experiment calib_fixture with the start values:
# message: in component skin (conductor): G = -
# command: calibrate
# args: calib_experiment.yaml --param block.C --format json
# after: test ! -s stdout.txt
# The model cannot be solved with the start values (G falls below 0 after 50 s): exit 3
# naming the experiment, the time and the component; no JSON printed.
vtm: 1
name: calibrate_solver_failure
tables:
  gfall: {x: {unit: s, values: [0, 50]}, y: {unit: W/K, values: [40, 0]}, extrapolation: linear}
components:
  block:   {type: thermal_mass, C: "60 kJ/K", T0: "20 degC"}
  ambient: {type: fixed_temperature, T: "20 degC"}
  heater:  {type: heat_source, node: block, Q: "2 kW"}
  skin:    {type: conductor, a: block, b: ambient, G: {lookup: gfall, x: time}}
simulation: {stop: "1000 s"}
