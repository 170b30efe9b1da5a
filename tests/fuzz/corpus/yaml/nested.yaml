vtm: 1
name: nested
components: {a: {type: thermal_mass, C: [[[[[[[[1]]]]]]]], T0: {{{}}}}}
