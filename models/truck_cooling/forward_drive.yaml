vtm: 1
name: truck_cooling_forward_drive
description: >
  A parameter set, not a model by itself: the drive of forward.yaml and
  forward_electric.yaml. Instead of road.csv's drive, a truck simulated forward with
  plugins/vehicle: a driver keeps the road's speed (limit_NREL2VAIL.csv, by the distance
  the truck has covered) with the accelerator, which is the engine's throttle, and the
  brakes, of which the retarder takes what it can; the engine drives the fan and pump
  and, through clutch, 12-speed gearbox and final drive, the 40 t truck on the road's
  grade (data/cycles/road_NREL2VAIL.csv). The auxiliaries' torque comes off the engine's
  before the clutch: on a climb at full throttle they slow the truck, at part throttle
  the driver asks for more fuel. Vehicle, gears and brakes as in scripts/truck_cooling_drive
  (its docstring), but shifting by speed alone (shift_schedule), and engine braking in
  proportion to the brake pedal (throttle = accel - brake: motored at that fraction of
  the friction torque).
plugins: [vehicle]
tables:
  road:  {file: ../../data/cycles/road_NREL2VAIL.csv, x_unit: m, y_unit: m}
  limit: {file: limit_NREL2VAIL.csv, x_unit: m, y_unit: m/s}
  # ISA: ambient pressure and temperature against elevation (25 degC at 1712 m, the
  # road's start, and a lapse of 6.5 K/km, as road.csv)
  isa_p:
    x: {unit: m, values: [1500, 2000, 2500, 3000, 3500]}
    y: {unit: Pa, values: [84556, 79495, 74682, 70108, 65764]}
    extrapolation: linear
  isa_T:
    x: {unit: m, values: [1500, 3500]}
    y: {unit: K, values: [299.528, 286.528]}
    extrapolation: linear
components:
  # ---- the drive ----
  target: {type: lookup, table: limit, x: car.x}
  driver: {type: driver, target: target.y, measured: car.v, kp: "0.5 s/m", ki: "0.02 1/m"}
  # the engine's throttle: the accelerator, or, braking, minus the brake pedal: the
  # engine motored at that fraction of its friction torque (engine braking; fuel cut,
  # half the friction work into the coolant as model.yaml), before the retarder and the
  # service brakes take the rest
  brake_neg: {type: gain, input: driver.brake, k: -1}
  throttle:  {type: sum, inputs: [driver.accel, brake_neg.y]}
  engine:
    type: engine
    speed: clutch.speed_engine
    throttle: throttle.y
    full_load: full_load
    fuel_rate: fuel_rate
    coolant: jacket
    coolant_heat: q_coolant
    charge_air: boost
    charge_air_heat: q_charge
    friction: motoring
    friction_coolant: 0.5
  # the fan's and pump's torque comes off the engine's before the clutch
  aux_torque:  {type: quotient, u1: aux_load.y, u2: clutch.speed_engine, k: "1 rad"}
  aux_neg:     {type: gain, input: aux_torque.y, k: -1}
  shaft:       {type: sum, inputs: [engine.torque, aux_neg.y]}
  clutch:      {type: clutch, speed: gearbox.speed_in, torque: shaft.y, idle: "600 rpm"}
  # 12-speed AMT, ratios 11.32 to 1.00 (geometric, assumed); up at 1450 rpm, down at
  # 1050 rpm of the next gear, as speeds of the truck [m/s] (wheel radius 0.49 m, final
  # drive 2.59)
  shift:
    type: shift_schedule
    speed: car.v
    up:   [2.54, 3.17, 3.95, 4.93, 6.15, 7.67, 9.57, 11.93, 14.88, 18.56, 23.15]
    down: [2.30, 2.86, 3.57, 4.46, 5.56, 6.93, 8.65, 10.79, 13.45, 16.78, 20.93]
  gearbox:
    type: gearbox
    gear: shift.gear
    ratios: [11.32, 9.077, 7.279, 5.837, 4.681, 3.754, 3.010, 2.414, 1.936, 1.552, 1.245, 1.0]
    efficiency: [0.97]
    torque: clutch.torque_out
    speed: final.speed_in
  final: {type: final_drive, ratio: 2.59, efficiency: 0.98, torque: gearbox.torque_out, speed: car.wheel_speed}
  # brakes: 150 kN at full pedal; the retarder takes up to 200 kW of it (derated when
  # the coolant is hot), the service brakes the rest
  brakes:      {type: product, inputs: [driver.brake], k: "150 kN"}
  braking:     {type: product, inputs: [brakes.y, car.v]}       # braking power asked for
  ret_demand:  {type: product, inputs: [braking.y, ret_derate.y]}
  retarder:    {type: retarder, demand: ret_demand.y, max_power: "200 kW", node: ret, speed: car.v, fade_speed: "2 m/s"}
  service:     {type: sum, inputs: [brakes.y, ret_force_neg.y]}
  ret_force_neg: {type: gain, input: retarder.force, k: -1}
  service_pos: {type: max, inputs: [service.y, "0 N"]}
  ret_push:    {type: gain, input: retarder.force, k: -1}
  car:
    type: vehicle
    mass: "40000 kg"
    m_rot: "2000 kg"           # rotating inertia, +5 % (assumed)
    Crr: 0.0055
    CdA: "6.0 m^2"
    rho_air: "1.0 kg/m^3"      # as road.csv (the road's air is 0.96 to 0.82 kg/m^3)
    road: road
    road_window: "100 m"
    wheel_radius: "0.49 m"
    torque: final.torque_out
    force: ret_push.y          # the retarder's braking force (its heat goes to the coolant)
    brake_force: service_pos.y
  # ---- what the cooling module reads of the drive ----
  n_engine:  {type: gain, input: clutch.speed_engine, k: 1}
  v_truck:   {type: gain, input: car.v, k: 1}
  elevation: {type: gain, input: car.elevation, k: 1}
  p_amb:     {type: lookup, table: isa_p, x: car.elevation}
  T_amb:     {type: lookup, table: isa_T, x: car.elevation}
  # The air path's laws as the power law dp = c sign(m)|m|^(e+1) with model.yaml's c_q at
  # 1.0 kg/m^3 (the density folded in, as before the seed's law was in libvtm): with
  # model.yaml's c_q laws the forward truck, braked to a crawl in the hairpin at 75.3 km
  # (2.5 km/h in first gear, the engine at 151 rpm below the clutch's idle), fails at
  # 4434 s in the fan (IDA_CONV_FAIL); either law alone (intake and outlet, or the two
  # cores) runs. Until that drive is fixed the forward runs keep the folded density.
  intake:  {type: ram_air, from: outside, to: front, speed: v_truck.y, CD: 0.5, c: 1.51, e: 1.8}
  outlet:  {type: ram_air, from: bay, to: outside, speed: v_truck.y, CD: 0.15, c: 4.52, e: 1.8}
  cac:
    type: heat_exchanger
    hot:  {from: boost, to: manifold, c: 25000, e: 1.8}
    cold: {from: front, to: mid, c: 5.42, e: 1.8}
    Gc: {lookup: cac_gc, x: cac.cold.m_flow, y: cac.hot.m_flow}
  radiator:
    type: heat_exchanger
    hot:  {from: radtop, to: tank, c2: 1.5e9, c1: 1.0e5}
    cold: {from: mid, to: shroud, c: 6.63, e: 1.8}
    Gc: {lookup: radiator_gc, x: radiator.cold.m_flow, y: radiator.hot.m_flow}
