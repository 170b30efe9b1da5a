# expect: 2
# message: include cycle:
# message: ./cycle_a.yaml -> ./cycle_b.yaml -> ./cycle_a.yaml
# where: cycle_b.yaml:3:11
# setup: printf 'vtm: 1\nname: a\ninclude: [cycle_b.yaml]\n' > cycle_a.yaml
# setup: printf 'vtm: 1\nname: b\ninclude: [cycle_a.yaml]\n' > cycle_b.yaml
# Two files that include each other: refused with the chain, not read 16 levels deep.
vtm: 1
name: include_cycle
include: [cycle_a.yaml]
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
