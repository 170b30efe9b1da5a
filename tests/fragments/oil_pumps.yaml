# The hydraulic pumps of the tractor's transmission oil circuit against engine speed
# (seed 002 section 3 "Transmission Oil Circuit", Table 7: volumetric flow rates at the
# rated 2200 rpm; "the flow rates for different engine speeds are linearly interpolated",
# here from zero flow at zero speed, a displacement pump's flow being proportional to its
# speed). Each pump is a flow_source whose V_flow is a lookup of the engine speed. The
# housing, gallery and return (one resistance) are made up for the test (tests/test_aux.c).
vtm: 1
name: oil_pumps
tables:
  # seed 002 Table 7 (L/s at 2200 rpm), from 0 at 0 rpm
  scavenge:  {x: {unit: rpm, values: [0, 2200]}, y: {unit: L/s, values: [0, 1.3]}}
  charge:    {x: {unit: rpm, values: [0, 2200]}, y: {unit: L/s, values: [0, 1.7]}}
  steering:  {x: {unit: rpm, values: [0, 2200]}, y: {unit: L/s, values: [0, 1.3]}}
  implement: {x: {unit: rpm, values: [0, 2200]}, y: {unit: L/s, values: [0, 0.1]}}
media:
  oil: {kind: liquid, rho: "850 kg/m^3", cp: "2000 J/(kg*K)"}
components:
  engine_speed: {type: gain, input: "2200 rpm", k: 1}   # set with --set engine_speed.input=...
  housing: {type: volume, medium: oil, V: "40 L", T0: "60 degC", reference: true, p0: "1 bar"}
  gallery: {type: volume, medium: oil, V: "2 L", T0: "60 degC"}
  scavenge_pump:  {type: flow_source, from: housing, to: gallery, V_flow: {lookup: scavenge, x: engine_speed.y}}
  charge_pump:    {type: flow_source, from: housing, to: gallery, V_flow: {lookup: charge, x: engine_speed.y}}
  steering_pump:  {type: flow_source, from: housing, to: gallery, V_flow: {lookup: steering, x: engine_speed.y}}
  implement_pump: {type: flow_source, from: housing, to: gallery, V_flow: {lookup: implement, x: engine_speed.y}}
  return: {type: resistance, from: gallery, to: housing, c2: 1.0e9}
outputs:
  traces: {interval: 1, variables: [scavenge_pump.V_flow, charge_pump.V_flow, steering_pump.V_flow, implement_pump.V_flow, return.m_flow]}
simulation: {start: 0, stop: 10}
