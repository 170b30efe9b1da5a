# ev_thermal at a fast charge (seed 003 Fig. 35: "FAST CHARGE ANALYSIS @ Tamb 35 degC,
# T_coolant_out_bat 45 degC"; "the pumps and fans are kept at max rpm, the chiller power is
# the power in surplus at the radiator needed to keep the coolant battery temperature below
# its limit"). The car stands; the charger delivers `battery.power` (-100 kW here; the study
# sets -110 and -150 kW); the state of charge is held at 0.5 (a capacity 1000 times the
# pack's) so that the run settles to the steady state of one state of charge; the chiller
# is not limited to the driving cycles' 3 kW.
vtm: 1
name: ev_thermal_fast_charge
include: [model.yaml]
components:
  amb: {T: "35 degC"}
  driver: {target: "0 m/s"}
  battery: {power: "-100 kW", capacity: "296000 A*h", SOC0: 0.5, T0: "45 degC"}
  battery_no_thermal: {capacity: "296000 A*h", SOC0: 0.5, T0: "45 degC"}
  pump_b: {speed: "400 rad/s"}
  pump_p: {speed: "400 rad/s"}
  fan_on: {type: product, inputs: [1]}
  chill_Q: {limits: ["0 W", "20 kW"]}
  chill_ctl: {limits: ["0 W", "20 kW"]}
outputs:
  traces: {file: ev_thermal_fast_charge.csv, interval: "60 s",
           variables: [{var: battery.Q_loss, unit: kW}, {var: rad_A.Q, unit: kW},
                       {var: rad_B.Q, unit: kW}, {var: pump_b.V_flow, unit: L/min},
                       {var: chiller.Q, unit: kW}, {var: chiller.W, unit: kW},
                       {var: pump_b.power, unit: kW}, {var: fans.y, unit: kW},
                       {var: chil.T, unit: degC}, {var: plate.T, unit: degC},
                       {var: battery.T, unit: degC}, air.y, config.config]}
  energy: {file: ev_thermal_fast_charge_energy.csv}
simulation: {stop: "4 h"}
