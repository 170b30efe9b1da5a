# expect: 2
# message: input of a switch (in its thresholds' unit) takes K, but this gives W
# at: 10:29
vtm: 1
name: switch_threshold_unit
# thresholds in kelvin for an input that is a power
components:
  blk: {type: thermal_mass, C: "1 kJ/K", T0: "300 K"}
  q: {type: heat_source, node: blk, Q: "50 W"}
  sw: {type: switch, input: q.Q, on_above: "350 K", off_below: "340 K"}
