# expect: 2
# message: more than 1000 includes read for one model
# setup: python3 -c "exec(\"for d in range(12):\n for i in range(10):\n  open('fan_%d_%d.yaml' % (d, i), 'w').write('vtm: 1\\\\nname: f\\\\ninclude: [%s]\\\\n' % ', '.join('fan_%d_%d.yaml' % (d + 1, j) for j in range(10)) if d < 11 else 'vtm: 1\\\\nname: f\\\\n')\")"
# timeout: 20
# Ten files per level, each including the ten of the next level: 10^12 reads without a cap.
vtm: 1
name: include_fanout
include: [fan_0_0.yaml]
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
