# expect: 2
# message: parameter skn.G: the model has no component 'skn' (did you mean 'skin'?)
# command: calibrate
# args: calib_experiment.yaml --param skn.G
vtm: 1
name: calibrate_unknown_component
components:
  block:   {type: thermal_mass, C: "60 kJ/K", T0: "20 degC"}
  ambient: {type: fixed_temperature, T: "20 degC"}
  heater:  {type: heat_source, node: block, Q: "2 kW"}
  skin:    {type: conductor, a: block, b: ambient, G: "30 W/K"}
simulation: {stop: "1000 s"}
