# expect: 2
# message: vtm: --set simulation.stop=1.7e308: simulation.stop = 1.7e+308 s: the run from -1.7e+308 s to 1.7e+308 s cannot be solved
# args: --set simulation.start=-1.7e308 --set simulation.stop=1.7e308
# A run of infinite length (stop - start overflows) was attempted: exit 3 "0 s of inf s".
vtm: 1
name: set_span_infinite
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "10 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "10 s"}
