# expect: 2
# message: include cycle: include_self.yaml -> ./include_self.yaml
# at: 7:11
# A file that includes itself (twice: that fan-out hung).
vtm: 1
name: include_self
include: [include_self.yaml, include_self.yaml]
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
