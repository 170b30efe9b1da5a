# expect: 0
# message: vtm: warning: simulation_no_stop.yaml gives no simulation stop: running to 1 s (the default)
# after: "$VTM_EXE" run simulation_no_stop.yaml --set simulation.stop=5 2>&1 | grep -q '^vtm: 5 s simulated' && ! "$VTM_EXE" run simulation_no_stop.yaml --set simulation.stop=5 2>&1 | grep -q warning
# FORMAT.md makes the simulation section optional; a model without a stop time runs the
# default 1 s, which a user did not ask for: the run says so (it ran silently before).
vtm: 1
name: no_stop
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
