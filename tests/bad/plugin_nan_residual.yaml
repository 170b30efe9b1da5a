# expect: 2
# message: hot (fixture_heater from plugin
# message: its term of equation a.energy is not finite
# at: 13:3
# command: check
# setup: cp "$VTM_FIXTURE_DIR/misbehave.so" .
vtm: 1
name: plugin_nan_residual
plugins: [misbehave]
components:
  a: {type: thermal_mass, C: "1000 J/K", T0: "350 K"}
  b: {type: thermal_mass, C: "1000 J/K", T0: "320 K"}
  hot: {type: fixture_heater, at: a, other: b, mode: nan, after: 0}
simulation: {stop: 10}
