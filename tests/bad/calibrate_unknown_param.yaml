# expect: 2
# message: parameter skin.GG: skin (conductor) has no parameter 'GG' (did you mean 'G'?)
# command: calibrate
# args: calib_experiment.yaml --param skin.GG
# A parameter the component lacks is a model error naming it, with the nearest name.
vtm: 1
name: calibrate_unknown_param
components:
  block:   {type: thermal_mass, C: "60 kJ/K", T0: "20 degC"}
  ambient: {type: fixed_temperature, T: "20 degC"}
  heater:  {type: heat_source, node: block, Q: "2 kW"}
  skin:    {type: conductor, a: block, b: ambient, G: "30 W/K"}
simulation: {stop: "1000 s"}
