# expect: 2
# message: hot (fixture_heater from plugin
# message: d(a.energy)/d(b.T) is not in the Jacobian pattern
# at: 13:3
# command: check
# setup: cp "$VTM_FIXTURE_DIR/misbehave.so" .
vtm: 1
name: plugin_unreserved_jacobian
plugins: [misbehave]
components:
  a: {type: thermal_mass, C: "1000 J/K", T0: "350 K"}
  b: {type: thermal_mass, C: "1000 J/K", T0: "320 K"}
  hot: {type: fixture_heater, at: a, other: b, mode: unreserved, after: 0}
simulation: {stop: 10}
