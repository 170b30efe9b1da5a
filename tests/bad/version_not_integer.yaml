# expect: 2
# message: unsupported format version "1"
# at: 4:6
vtm: "1"
name: version_not_integer
# The version is the integer 1 (FORMAT.md); a string "1" and 1.0 were accepted.
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
simulation: {stop: "10 s"}
