# Fan control as the maximum of PI controllers plus the A/C two-state demand
# (seed 002, section 3 "Vistronic Fan Drive", Tables 5 and 6): three PI controllers
# (KP 120, KI 2: rpm per K and rpm per K and second) on the top-tank, intake-manifold and
# oil-cooler-inlet temperatures, their set points the top-tank target against engine
# speed (Table 5 with the PTO engaged, Table 6 without, linearly interpolated), 75 degC
# and 90 degC; the A/C demand 1200 rpm while the A/C is on, else 650 rpm; the fan speed
# the maximum of the four. The plant around it (a top tank cooled through a conductance
# proportional to fan speed, fixed manifold and oil temperatures) is made up for the test
# (tests/test_aux.c): at steady state the top tank sits at its set point and the fan
# turns at w = Q / (g (T_set - T_amb)).
vtm: 1
name: fan_control
tables:
  # seed 002 Table 5: target top-tank temperature if the PTO is engaged
  toptank_pto: {x: {unit: rpm, values: [1000, 1400, 2000, 2100, 2200]},
                y: {unit: degC, values: [98, 104, 99, 98, 97]}}
  # seed 002 Table 6: target top-tank temperature if the PTO is not engaged
  toptank_nopto: {x: {unit: rpm, values: [1000, 1400, 2000, 2100, 2200]},
                  y: {unit: degC, values: [94, 95, 95, 94, 93]}}
components:
  # operating point (set with --set): engine speed, PTO engaged (1) or not (0), A/C on (1) or off (0)
  engine_speed: {type: gain, input: "1400 rpm", k: 1}
  pto: {type: gain, input: 0, k: 1}
  ac: {type: gain, input: 1, k: 1}
  # the control (seed 002 Tables 5-6, KP 120, KI 2)
  toptank_set: {type: select, condition: pto.y, threshold: 0.5,
                a: {lookup: toptank_pto, x: engine_speed.y}, b: {lookup: toptank_nopto, x: engine_speed.y}}
  pi_toptank: {type: pi, measured: toptank.T, setpoint: toptank_set.y, action: reverse,
               kp: "120 rpm/K", ki: "2 rpm/(K*s)", limits: ["0 rpm", "2500 rpm"]}
  pi_manifold: {type: pi, measured: manifold.T, setpoint: "75 degC", action: reverse,
                kp: "120 rpm/K", ki: "2 rpm/(K*s)", limits: ["0 rpm", "2500 rpm"]}
  pi_oil: {type: pi, measured: oil_in.T, setpoint: "90 degC", action: reverse,
           kp: "120 rpm/K", ki: "2 rpm/(K*s)", limits: ["0 rpm", "2500 rpm"]}
  ac_demand: {type: select, condition: ac.y, threshold: 0.5, a: "1200 rpm", b: "650 rpm"}
  fan_speed: {type: max, inputs: [pi_toptank.y, pi_manifold.y, pi_oil.y, ac_demand.y]}
  # the plant (made up for the test)
  toptank: {type: thermal_mass, C: "50 kJ/K", T0: "90 degC", heat: "60 kW"}
  ambient: {type: fixed_temperature, T: "25 degC"}
  cooling: {type: conductor, a: toptank, b: ambient, G: cooling_G.y}
  cooling_G: {type: product, inputs: [fan_speed.y], k: "4 W*s/(K*rad)"}
  manifold: {type: fixed_temperature, T: "60 degC"}
  oil_in: {type: fixed_temperature, T: "80 degC"}
outputs:
  traces: {interval: 100, variables: [{var: toptank.T, unit: degC}, {var: fan_speed.y, unit: rpm},
           {var: pi_toptank.y, unit: rpm}, {var: ac_demand.y, unit: rpm}]}
simulation: {start: 0, stop: 3000, rtol: 1e-8, atol: 1e-8}
