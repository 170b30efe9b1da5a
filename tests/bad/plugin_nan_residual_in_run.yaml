# expect: 3
# message: in component hot (fixture_heater from plugin
# message: its term of equation a.energy is nan
# args: --out out.csv
# setup: cp "$VTM_FIXTURE_DIR/misbehave.so" .
vtm: 1
name: plugin_nan_residual_in_run
plugins: [misbehave]
components:
  a: {type: thermal_mass, C: "1000 J/K", T0: "350 K"}
  b: {type: thermal_mass, C: "1000 J/K", T0: "320 K"}
  hot: {type: fixture_heater, at: a, other: b, mode: nan, after: 2}
simulation: {stop: 10}
