# expect: 2
# message: parameter skin.a is not a number (it names a node)
# command: calibrate
# args: calib_experiment.yaml --param skin.a
# Only numeric parameters can be fitted: a node, a medium, a table are refused.
vtm: 1
name: calibrate_not_a_number
components:
  block:   {type: thermal_mass, C: "60 kJ/K", T0: "20 degC"}
  ambient: {type: fixed_temperature, T: "20 degC"}
  heater:  {type: heat_source, node: block, Q: "2 kW"}
  skin:    {type: conductor, a: block, b: ambient, G: "30 W/K"}
simulation: {stop: "1000 s"}
