# expect: 0
# args: --set simulation.stop=10min --set simulation.start=60 --set simulation.rtol=1e-8 --set simulation.atol=1e-8 --set simulation.max_step=5s --out t.csv
# after: test "$(head -2 t.csv | tail -1 | cut -d, -f1)" = 60 && test "$(tail -1 t.csv | cut -d, -f1)" = 600
# after: grep -q "540 s simulated" stderr.txt
vtm: 1
name: set_settings_change_the_run
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
outputs:
  traces: {interval: "10 s", variables: [block.T]}
