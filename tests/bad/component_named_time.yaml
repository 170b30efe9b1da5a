# expect: 2
# message: 'time' is not a valid component name
# at: 8:3
# A component 'time' was accepted; 'time' as a reference means the simulation time.
vtm: 1
name: component_named_time
components:
  time: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
