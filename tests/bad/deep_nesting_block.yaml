# expect: 2
# message: YAML nested deeper than 64 levels
# at: 76:65
# setup: python3 -c "print(''.join(' ' * i + 'k%d:' % i + chr(10) for i in range(2000)))" >> deep_nesting_block.yaml
# timeout: 10
# Block mappings nested by indentation, 2000 deep.
vtm: 1
name: deep_nesting_block
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
