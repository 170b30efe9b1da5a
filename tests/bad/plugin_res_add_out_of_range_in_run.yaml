# expect: 3
# message: in component hot (fixture_heater from plugin
# message: res_add: equation index 1000000 is out of range
# args: --out out.csv
# setup: cp "$VTM_FIXTURE_DIR/misbehave.so" .
vtm: 1
name: plugin_res_add_out_of_range_in_run
plugins: [misbehave]
components:
  a: {type: thermal_mass, C: "1000 J/K", T0: "350 K"}
  b: {type: thermal_mass, C: "1000 J/K", T0: "320 K"}
  hot: {type: fixture_heater, at: a, other: b, mode: res_index, after: 2}
simulation: {stop: 10}
