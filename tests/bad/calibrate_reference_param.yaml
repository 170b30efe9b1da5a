# expect: 2
# message: parameter heater.Q is not a constant number in the model
# command: calibrate
# args: calib_experiment.yaml --param heater.Q
# A parameter written as a reference has no value of its own to fit.
vtm: 1
name: calibrate_reference_param
components:
  block:   {type: thermal_mass, C: "60 kJ/K", T0: "20 degC"}
  ambient: {type: fixed_temperature, T: "20 degC"}
  power:   {type: heat_source, node: ambient, Q: "2 kW"}
  heater:  {type: heat_source, node: block, Q: power.Q}
  skin:    {type: conductor, a: block, b: ambient, G: "30 W/K"}
simulation: {stop: "1000 s"}
