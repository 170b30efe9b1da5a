# expect: 2
# message: cannot be solved in double precision: its length must be finite and above 1e-9 of its times
# at: 11:33
# start 1e20 s, stop one ulp later: IDAS failed at t = 1e20 s ("tout1 too close to t0",
# exit 3); -1.7e308 to 1.7e308 s (length inf) failed the same way after "0 s of inf s".
vtm: 1
name: simulation_span_unresolvable
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "10 degC"}
simulation: {start: 1e20, stop: 1.0000000000000001e20}
