# expect: 6
# after: grep -q "d(a.energy)/d(a.T): analytic 20, finite difference 10" stdout.txt
# command: check
# args: --jacobian
# setup: cp "$VTM_FIXTURE_DIR/misbehave.so" .
vtm: 1
name: plugin_wrong_jacobian
plugins: [misbehave]
components:
  a: {type: thermal_mass, C: "1000 J/K", T0: "350 K"}
  b: {type: thermal_mass, C: "1000 J/K", T0: "320 K"}
  hot: {type: fixture_heater, at: a, other: b, mode: wrong_jac, after: 0}
simulation: {stop: 10}
