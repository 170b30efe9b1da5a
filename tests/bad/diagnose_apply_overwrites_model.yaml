# expect: 2
# message: refusing to overwrite it
# command: diagnose
# args: exp.yaml --apply diagnose_apply_overwrites_model.yaml
# setup: printf 'vtm-experiment: 1\ndata: {file: d.csv, time: {column: t, unit: s}}\nmeasure:\n  block.T: {column: T, unit: K, sigma: "0.1 K"}\n' > exp.yaml
# setup: printf 't,T\n0,293.15\n100,293.9\n200,294.5\n300,295.2\n' > d.csv
# after: grep -q 'name: apply_onto_model' diagnose_apply_overwrites_model.yaml
# --apply naming the model diagnosed: refused, the model left as it was.
vtm: 1
name: apply_onto_model
components:
  block: {type: thermal_mass, C: "10 kJ/K", T0: "20 degC"}
  amb:   {type: fixed_temperature, T: "20 degC"}
  heat:  {type: heat_source, node: block, Q: "100 W"}
  skin:  {type: conductor, a: block, b: amb, G: "5 W/K"}
simulation: {stop: "300 s"}
