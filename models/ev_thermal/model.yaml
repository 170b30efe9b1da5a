# ev_thermal -- powertrain and thermal system of a high-performance electric sedan
# (seed 003, Dallara / Modelon): a driver follows a speed profile; three motors (front,
# rear_1, rear_2) drive the wheels; a battery feeds them and the thermal loads (pumps,
# fans, compressor); two coolant loops with two radiators and a chiller are switched by
# two 4-way valves between configuration 0 (all in series), 1 (battery favoured) and
# 2 (powertrain favoured) by the cooling_config controller (seed 003 section 4, Fig. 17).
#
# Where the numbers come from: "seed" = seed 003 with its section/figure; "ours" = an
# assumption stated here because the seed does not give it (the seed's case study is
# confidential: "the specifics of the variable system configuration are confidential").
# See README.md, section ev_thermal, for the study and the table of results.
#
# Plumbing (coolant segments between the two 4-way valves v1 and v2):
#   L1: l1 -> chil (chiller) -> pump_b -> plate (battery cold plate)   -> v1.a
#   L2: radB (small radiator) -> l2                                     -> v2.a
#   R1: r1 -> pump_p -> pt (motor stator jackets) -> pt_out             -> v1.c
#   R2: radA (large radiator) -> r2                                     -> v2.c
#   v1: a=plate, b=radB, c=pt_out, d=radA;  v2: a=l2, b=l1, c=r2, d=r1
#   config 0: v1 crossed, v2 straight: L1 -> R2 -> R1 -> L2 -> L1, one series loop
#   config 1: both crossed: {L1, R2} battery + chiller + large radiator, {R1, L2}
#   config 2: both straight: {L1, L2} battery + chiller + small radiator, {R1, R2}
vtm: 1
name: ev_thermal
plugins: [ev, vehicle]
description: >
  Seed 003 EV: NEDC here; us06.yaml and dimensioning.yaml swap the cycle, fast_charge.yaml
  is the fast-charge cooling table. Run scripts/ev_thermal_study for the study.

media:
  # 50 % water-glycol, properties over T (data/media/water_glycol_50.csv; the seed names
  # no coolant: ours)
  coolant: {kind: liquid, library: water_glycol_50}

tables:
  # Cell (a 250 A*h parallel group) open-circuit voltage: a generic NMC curve (ours)
  ocv:
    x: {unit: "1", values: [0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]}
    y: {unit: V, values: [3.00, 3.30, 3.45, 3.55, 3.61, 3.66, 3.71, 3.79, 3.88, 3.96, 4.06, 4.18]}
  # Cell group internal resistance over SOC x T: the shape ours, the level set so that the
  # pack's ohmic heat is 3.8 kW at a 100 kW fast charge with the coolant at 45 degC (seed
  # Fig. 35: battery heat rejection 3.8 kW at 100 kW; scripts/ev_thermal_study prints it)
  R_cell:
    x: {unit: "1", values: [0, 0.2, 0.5, 0.8, 1.0]}
    y: {unit: degC, values: [0, 25, 45, 60]}
    z: {unit: mOhm, values: [[1.674, 1.093, 0.847, 0.768], [1.379, 0.896, 0.699, 0.640],
                             [1.280, 0.837, 0.650, 0.591], [1.280, 0.837, 0.650, 0.591],
                             [1.409, 0.926, 0.719, 0.650]]}
  # Motor + inverter efficiency over speed x torque (ours: a generic PMSM map shape)
  eff:
    x: {unit: rpm, values: [0, 1000, 3000, 6000, 10000, 14000, 18000]}
    y: {unit: N*m, values: [0, 20, 50, 100, 200, 350]}
    z: {unit: "1", values: [[0.60, 0.70, 0.72, 0.70, 0.64, 0.55],
                            [0.70, 0.84, 0.87, 0.86, 0.82, 0.76],
                            [0.74, 0.89, 0.93, 0.93, 0.91, 0.88],
                            [0.76, 0.91, 0.94, 0.95, 0.94, 0.92],
                            [0.75, 0.90, 0.94, 0.95, 0.94, 0.92],
                            [0.72, 0.88, 0.92, 0.93, 0.92, 0.90],
                            [0.68, 0.85, 0.90, 0.91, 0.90, 0.88]]}
  # Radiators: conductance [W/K] from the radiator's coolant (one volume, so at its outlet
  # temperature) to the ambient, over the air speed at the core. The large one passes
  # 3.8 kW with 45 degC coolant in, 35 degC air, 5.5 m/s and 15 L/min (seed Fig. 35:
  # radiator 3.8 kW): an ETD conductance Gc = 380 W/K, which on the outlet temperature is
  # Gc / (1 - Gc / (m cp)) = 652 W/K (m cp = 910 W/K at 15 L/min). The shape over air speed
  # is ours (as seed Fig. 10: rising and flattening); the small one is 60 % of the large.
  gc_A:
    x: {unit: m/s, values: [0, 2, 5.5, 10, 20, 40]}
    y: {unit: W/K, values: [69, 343, 652, 892, 1201, 1544]}
  gc_B:
    x: {unit: m/s, values: [0, 2, 5.5, 10, 20, 40]}
    y: {unit: W/K, values: [41, 206, 391, 535, 721, 926]}
  # Power derating by coolant temperature (seed 3.4 and 4: "when either the battery or the
  # powertrain coolant temperature approaches the limit values, a gradual power derating
  # is applied"; the limits are ours)
  derate_bat:
    x: {unit: degC, values: [50, 58]}
    y: {unit: "1", values: [1, 0.3]}
  derate_pt:
    x: {unit: degC, values: [65, 75]}
    y: {unit: "1", values: [1, 0.3]}
  pump_speed:
    x: {unit: degC, values: [38, 45]}
    y: {unit: rad/s, values: [120, 400]}
  # Valve positions per configuration (0 straight, 1 crossed; see the plumbing above)
  v1_pos:
    x: {unit: "1", values: [0, 1, 2]}
    y: {unit: "1", values: [1, 1, 0]}
  v2_pos:
    x: {unit: "1", values: [0, 1, 2]}
    y: {unit: "1", values: [0, 1, 0]}

inputs:
  cycle: {file: cycles/nedc.csv, time: {column: time_s, unit: s},
          columns: {speed: {column: speed_kmh, unit: km/h}}, interpolation: linear}

components:
  # ---- ambient (seed Figs. 19, 27, 31: Tamb 33 degC) ------------------------------------
  amb: {type: fixed_temperature, T: "33 degC"}

  # ---- vehicle and driver ---------------------------------------------------------------
  # mass, CdA, Crr ours (a 2.3 t sedan with a 100 kWh pack and three motors)
  car: {type: vehicle, mass: "2300 kg", m_rot: "60 kg", Crr: 0.009, CdA: "0.58 m^2",
        torque: wheel_torque.y, wheel_radius: "0.34 m", brake_force: friction.y}
  driver: {type: driver, target: cycle.speed, measured: car.v, kp: "0.3 s/m", ki: "0.1 1/m"}
  # motors: command = accelerator x derating - brake (seed 3.1: "the control logic applies a
  # progressive power derating"; braking: regen_share below)
  derate_b: {type: lookup, table: derate_bat, x: plate.T}
  derate_p: {type: lookup, table: derate_pt, x: pt_out.T}
  # and the pack's available power (ours): the command scaled by P_max / 500 kW where that
  # is below 1, so that the motors' demand (at most ~370 kW electrical) stays within
  # OCV^2 / (4 R) as the pack empties; P_max through a 1 s lag (a BMS's filtered limit,
  # which also breaks the loop P_max -> power -> command)
  pmax: {type: lag, input: battery.P_max, tau: "1 s"}
  derate_P: {type: quotient, u1: pmax.y, u2: "500 kW"}
  derate: {type: min, inputs: [derate_b.y, derate_p.y, derate_P.y, 1]}
  drive: {type: product, inputs: [driver.accel, derate.y]}
  braking: {type: gain, input: driver.brake, k: -1}
  command: {type: sum, inputs: [drive.y, braking.y]}
  # friction brakes: 20 kN at full pedal (ours, 0.9 g)
  friction: {type: gain, input: driver.brake, k: "20000 N"}
  # single-speed reduction 9.5 (ours: 18000 rpm at 230 km/h), no loss outside the map
  motor_speed: {type: product, inputs: [car.v], k: "27.941176 rad/m"}  # 9.5 / 0.34 m
  motor_torque: {type: sum, inputs: [front.torque, rear_1.torque, rear_2.torque]}
  wheel_torque: {type: gain, input: motor_torque.y, k: 9.5}

  # ---- motors (seed 3.2, Figs. 8-9): peak/continuous power ours; winding -> stator core
  # (thermal mass) -> coolant in pt; regen_share 0.1 (seed 3.2: "the motors assist the
  # mechanical brakes by providing a torque of up to 10% that available") ----------------
  front: &motor {type: motor, speed: motor_speed.y, command: command.y, efficiency: eff,
                 max_torque: "250 N*m", peak_power: "110 kW", continuous_power: "55 kW",
                 regen_share: 0.1, C: "6 kJ/K", coolant: stator_f, G: "60 W/K", T0: "42 degC",
                 T_derate: "150 degC", T_max: "180 degC"}
  rear_1: {<<: *motor, coolant: stator_1}
  rear_2: {<<: *motor, coolant: stator_2}
  stator_f: &stator {type: thermal_mass, C: "12 kJ/K", T0: "42 degC"}
  stator_1: *stator
  stator_2: *stator
  jacket_f: &jacket {type: conductor, a: stator_f, b: pt, G: "150 W/K"}
  jacket_1: {<<: *jacket, a: stator_1}
  jacket_2: {<<: *jacket, a: stator_2}

  # ---- battery (seed 3.2, Figs. 6-7): 108 cells in series of 250 A*h (100 kWh, ours);
  # cells 550 kJ/K and 400 W/K to the plate (ours); start 42 degC, SOC 0.95 (seed 5) -----
  battery: {type: battery, power: load.y, ocv: ocv, R: R_cell, capacity: "296 A*h",
            series: 108, C: "550 kJ/K", plate: plate, G: "400 W/K", SOC0: 0.95, T0: "42 degC"}
  # the electrical loads: motors plus the thermal loads (pumps, fans, compressor: seed 5,
  # "the vehicle range is calculated with and without considering the power consumption
  # due to the thermal components")
  traction: {type: sum, inputs: [front.P_elec, rear_1.P_elec, rear_2.P_elec]}
  thermal_loads: {type: sum, inputs: [pump_b.power, pump_p.power, fans.y, chiller.W]}
  load: {type: sum, inputs: [traction.y, thermal_loads.y]}
  motor_heat: {type: sum, inputs: [front.Q, rear_1.Q, rear_2.Q]}  # powertrain heat rejection (traced)
  # the same pack without the thermal loads, for "range without thermal loads": its cells
  # follow the real pack's temperature (a fixed temperature at battery.T, 1 MW/K)
  pack_only: {type: fixed_temperature, T: battery.T}
  battery_no_thermal: {type: battery, power: traction.y, ocv: ocv, R: R_cell,
                       capacity: "296 A*h", series: 108, C: "550 kJ/K", plate: pack_only,
                       G: "1 MW/K", SOC0: 0.95, T0: "42 degC"}

  # ---- coolant: 8 L in all (seed 4, Fig. 18: 8 L and 24 L), start 42 degC (seed 5) -----
  l1:     &vol {type: volume, medium: coolant, V: "0.32 L", T0: "42 degC"}
  chil:   {<<: *vol, V: "0.6 L"}
  plate:  {<<: *vol, V: "2.0 L", reference: true}
  radB:   {<<: *vol, V: "1.0 L"}
  l2:     *vol
  r1:     *vol
  pt:     {<<: *vol, V: "1.2 L"}
  pt_out: *vol
  radA:   {<<: *vol, V: "1.6 L"}
  r2:     *vol

  # pumps: at full speed 15 L/min and 0.10 kW each at a loop's 2 bar (seed Fig. 35:
  # coolant flow 15 L/min, pump electric power 0.10 kW; curve ours); speed from 30 % with
  # the hotter coolant at 38 degC to full at 45 degC (ours)
  pump_w: {type: lookup, table: pump_speed, x: hottest.y}
  pump_b: &pump {type: pump, from: chil, to: plate, speed: pump_w.y, R1: 1.875, R2: 0,
                 R3: 1.6e12, efficiency: 0.5}
  pump_p: {<<: *pump, from: r1, to: pt}
  # segment resistances (ours): 1.4e12 Pa s^2/m^6 per segment, 0.1e12 per valve path
  r_chil:  {type: resistance, from: l1, to: chil, c2: 1.4e12}
  r_radB:  {type: resistance, from: radB, to: l2, c2: 1.4e12}
  r_pt:    {type: resistance, from: pt, to: pt_out, c2: 1.4e12}
  r_radA:  {type: resistance, from: radA, to: r2, c2: 1.4e12}
  v1: {type: valve4, a: plate, b: radB, c: pt_out, d: radA, c2: 1e11, position: v1_lag.y}
  v2: {type: valve4, a: l2, b: l1, c: r2, d: r1, c2: 1e11, position: v2_lag.y}
  # the valves move in 2 s (ours)
  v1_lag: {type: lag, input: {lookup: v1_pos, x: config.config}, tau: "1 s"}
  v2_lag: {type: lag, input: {lookup: v2_pos, x: config.config}, tau: "1 s"}

  # the configuration controller (seed 4, Fig. 24): thresholds ours
  config: {type: cooling_config, battery: plate.T, powertrain: pt_out.T,
           battery_on: "40 degC", battery_off: "37 degC",
           powertrain_on: "55 degC", powertrain_off: "50 degC"}

  # ---- radiators: conductances to the ambient, Gc over the air speed at the core = the
  # larger of ram air (0.25 x vehicle speed, ours) and the fans' 5.5 m/s (seed 3.3: "the
  # maximum available between the effect of the vehicle speed and the performance of the
  # fan"; seed Fig. 35: 5.5 m/s, fans 0.32 kW) -----------------------------------------
  ram: {type: gain, input: car.v, k: 0.25}
  fan_air: {type: gain, input: fan_on.y, k: "5.5 m/s"}
  air: {type: max, inputs: [ram.y, fan_air.y, "0.5 m/s"]}  # 0.5 m/s: still air (ours)
  rad_A: {type: conductor, a: radA, b: amb, G: {lookup: gc_A, x: air.y}}
  rad_B: {type: conductor, a: radB, b: amb, G: {lookup: gc_B, x: air.y}}
  # fans on while the hotter coolant is above 45 degC (off below 42) and ram air is below
  # the fans' 5.5 m/s (above 23 m/s vehicle speed they are off; on again below 21 m/s)
  hottest: {type: max, inputs: [plate.T, pt_out.T]}
  fan_warm: {type: switch, input: hottest.y, on_above: "45 degC", off_below: "42 degC"}
  fan_slow: {type: switch, input: car.v, on_above: "23 m/s", off_below: "21 m/s", on: 0, off: 1}
  fan_on: {type: product, inputs: [fan_warm.y, fan_slow.y]}
  fans: {type: product, inputs: [fan_on.y], k: "320 W"}

  # ---- chiller: holds the battery coolant at 45 degC (seed Fig. 35: T_coolant_out_bat
  # 45 degC), at most 3 kW (seed 5: "a maximum available cooling power of 3 kW"), COP 1.3
  # (seed Fig. 35: COP HVAC 1.3) ------------------------------------------------------
  chill_ctl: {type: pi, measured: plate.T, setpoint: "45 degC", kp: "1000 W/K", ki: "50 W/(K*s)",
              limits: ["0 W", "3000 W"], action: reverse, y0: "0 W"}
  chill_Q: {type: clamp, input: chill_ctl.y, limits: ["0 W", "3000 W"]}  # the pi's limits are its anti-windup
  chiller: {type: chiller, node: chil, Q: chill_Q.y, COP: 1.3}

outputs:
  traces: {file: ev_thermal.csv, interval: "10 s",
           variables: [cycle.speed, {var: car.v, unit: km/h}, {var: car.x, unit: km},
                       battery.SOC, battery_no_thermal.SOC, {var: battery.E, unit: kWh},
                       {var: battery_no_thermal.E, unit: kWh},
                       {var: battery.T, unit: degC}, {var: plate.T, unit: degC},
                       {var: pt_out.T, unit: degC}, {var: front.T, unit: degC},
                       config.config, {var: chiller.Q, unit: kW}, {var: chiller.W, unit: kW},
                       {var: traction.y, unit: kW}, {var: thermal_loads.y, unit: kW},
                       {var: battery.Q_loss, unit: kW}, {var: motor_heat.y, unit: kW},
                       derate.y, derate_b.y, derate_p.y]}
  energy: {file: ev_thermal_energy.csv}
simulation: {stop: "4720 s", rtol: 1e-6, atol: 1e-6}
