vtm-experiment: 1
# Seed 002 (A. Zora, 2004), Table 19, AXLE test: dyno torque on the rear final drives, 9th gear, PTO off, A/C on, tail wind 11 km/h.
# Each of the six readings is a steady operating point: the model runs to its steady state at
# the row's conditions (engine speed, wind, upwind ambient, set-up) and is compared there.
# sigma: 1 % of the six readings' mean (rounded), so that calibration weighs every quantity
# by its percentage error, the measure of the thesis (Tables 18, 20, 22) and of the aim.
name: axle
steady: true
data: {file: ../../data/measured/tractor_cem/axle_test.csv}
drive:
  test:
    rpm:       {column: engine_rpm, unit: rpm}
    wind:      {column: wind_kmh, unit: km/h}
    wind_sign: {column: wind_sign, unit: "1"}
    amb:       {column: amb_rear_C, unit: degC}   # the upwind ambient (Table 12)
    amb_front: {column: amb_front_C, unit: degC}   # the air at the engine's air filter
    pto:       {column: pto, unit: "1"}
    ac:        {column: ac, unit: "1"}
    gear:      {column: gear, unit: "1"}
    housing:   {column: housing, unit: "1"}
measure:
  top_tank.T:        {column: toptank_C, unit: degC, sigma: "1.1 K"}
  manifold.y:        {column: manifold_C, unit: degC, sigma: "0.7 K"}
  oil_cooler_in.T:   {column: oc_in_C, unit: degC, sigma: "0.88 K"}
  oil_cooler_out.T:  {column: oc_out_C, unit: degC, sigma: "0.77 K"}
  fuel_return.T:     {column: fc_in_C, unit: degC, sigma: "0.73 K"}
  fuel_cooler_out.T: {column: fc_out_C, unit: degC, sigma: "0.62 K"}
  fan.y:             {column: fan_rpm, unit: rpm, sigma: "24 rpm"}
  axle_torque.y:     {column: axle_torque_kNm, unit: kN*m, sigma: "0.3 kN*m"}
# Start values only (the steady state does not depend on them): each point starts from its own
# readings, so that it settles in fewer steps and without a large start-up transient.
initial:
  jacket.T0:          {column: toptank_C, unit: degC}
  top_tank.T0:        {column: toptank_C, unit: degC}
  bottom_tank.T0:     {column: toptank_C, unit: degC}
  sump.T0:            {column: oc_in_C, unit: degC}
  oil_cooler_in.T0:   {column: oc_in_C, unit: degC}
  oil_cooler_out.T0:  {column: oc_out_C, unit: degC}
  fuel_return.T0:     {column: fc_in_C, unit: degC}
  fuel_cooler_out.T0: {column: fc_out_C, unit: degC}
  tank.T0:            {column: fc_out_C, unit: degC}
  pi_toptank.y0:      {column: fan_rpm, unit: rpm}
