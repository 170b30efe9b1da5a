# expect: 2
# message: parameter skin.G: bound '10 kg'
# command: calibrate
# args: calib_experiment.yaml --param skin.G=10..100kg
# Bounds in a unit that does not fit the parameter.
vtm: 1
name: calibrate_bad_bounds
components:
  block:   {type: thermal_mass, C: "60 kJ/K", T0: "20 degC"}
  ambient: {type: fixed_temperature, T: "20 degC"}
  heater:  {type: heat_source, node: block, Q: "2 kW"}
  skin:    {type: conductor, a: block, b: ambient, G: "30 W/K"}
simulation: {stop: "1000 s"}
