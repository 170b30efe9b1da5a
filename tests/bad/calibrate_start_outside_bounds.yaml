# expect: 2
# message: parameter skin.G: the start value 30 W/K is outside the bounds 35 .. 100 W/K
# command: calibrate
# args: calib_experiment.yaml --param skin.G=35..100
vtm: 1
name: calibrate_start_outside_bounds
components:
  block:   {type: thermal_mass, C: "60 kJ/K", T0: "20 degC"}
  ambient: {type: fixed_temperature, T: "20 degC"}
  heater:  {type: heat_source, node: block, Q: "2 kW"}
  skin:    {type: conductor, a: block, b: ambient, G: "30 W/K"}
simulation: {stop: "1000 s"}
