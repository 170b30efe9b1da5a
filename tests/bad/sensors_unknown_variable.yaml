# expect: 2
# message: sensor block.T reads probe.z, which is no variable of the model
# at: 11:12
# A sensors: entry must read a variable of the model.
vtm: 1
name: sensors_unknown
components:
  block: {type: thermal_mass, C: "10 kJ/K", T0: "20 degC"}
  probe: {type: lag, input: block.T, tau: 10}
sensors:
  block.T: probe.z
simulation: {stop: "10 s"}
