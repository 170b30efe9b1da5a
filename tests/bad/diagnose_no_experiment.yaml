# expect: 1
# message: diagnose needs a model and at least one experiment
# command: diagnose
# A diagnosis without an experiment is a usage error.
vtm: 1
name: no_experiment
components:
  block: {type: thermal_mass, C: "10 kJ/K", T0: "20 degC"}
