# expect: 3
# message: experiment cmp: 
# message: in component skin (conductor): G = -
# command: compare
# args: exp.yaml --format json
# setup: printf 'vtm-experiment: 1\nname: cmp\ndata: {file: cmp_data.csv, time: {column: t_s, unit: s}}\nmeasure:\n  block.T: {column: T_C, unit: degC}\n' > exp.yaml
# after: test ! -s stdout.txt
# A run that fails during compare (G falls below 0 after 50 s): exit 3 naming the
# experiment, the time and the component; no JSON printed.
vtm: 1
name: compare_solver_failure
tables:
  gfall: {x: {unit: s, values: [0, 50]}, y: {unit: W/K, values: [40, 0]}, extrapolation: linear}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: {lookup: gfall, x: time}}
simulation: {stop: "100 s"}
