%YAML 1.1
---
vtm: 1
name: "block \u00e9 \x41"
description: |
  literal
  text
components:
  ? block
  : type: thermal_mass
    C: '1 kJ/K'
    T0: !!str 293.15
  amb: {type: fixed_temperature, T: "20 degC"}
  leak:
    - not: a mapping
...
