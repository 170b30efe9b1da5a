vtm: 1
name: battery_bench
description: >
  Nominal model of a bench test (docs/worked_example.md): a battery module standing on an
  aluminium base plate in a climate chamber. Heater pads under the plate are driven by a
  programmable supply whose power is logged; the chamber air temperature is logged too.
  Capacities from the weighed masses and datasheet heat capacities, conductances from
  handbook correlations: the numbers an engineer starts from before seeing the data.
inputs:
  bench:                            # the bench log: heater power and chamber air
    file: measured.csv
    time: {column: t_s, unit: s}
    columns: {Q: {column: heater_W, unit: W}, T_air: {column: T_chamber_C, unit: degC}}
    interpolation: previous         # the logger holds each sample for its 30 s interval
components:
  plate:   {type: thermal_mass, C: "8 kJ/K", T0: "25 degC"}    # 9 kg aluminium, 900 J/(kg K)
  module:  {type: thermal_mass, C: "45 kJ/K", T0: "25 degC"}   # 40 kg of cells, 1.1 kJ/(kg K) datasheet
  chamber: {type: fixed_temperature, T: bench.T_air}
  heater:  {type: heat_source, node: plate, Q: bench.Q}         # heater pads under the plate
  contact: {type: conductor, a: plate, b: module, G: "30 W/K"}  # gap pad, 0.3 m2, 1 mm, 0.1 W/(m K)
  skin:    {type: conductor, a: module, b: chamber, G: "8 W/K"} # module housing, natural convection 1.6 m2 x 5 W/(m2 K)
  plate_skin: {type: conductor, a: plate, b: chamber, G: "2 W/K"}  # plate edges and feet
outputs:
  traces: {file: battery_bench.csv, interval: "60 s", variables: [{var: plate.T, unit: degC}, {var: module.T, unit: degC}]}
simulation: {start: 0, stop: "9000 s", rtol: 1e-8, atol: 1e-8}
