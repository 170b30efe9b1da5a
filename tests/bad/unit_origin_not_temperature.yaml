# expect: 2
# message: unit "W/K @ 20" has an origin (a shift such as '@ 20'): only a temperature may be shifted
# at: 10:48
# UDUNITS shifts any unit with '@' (or from, after, ref): "40 W/K @ 20" ran as 60 W/K, exit 0.
vtm: 1
name: unit_origin_not_temperature
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K @ 20"}
simulation: {stop: "10 s"}
