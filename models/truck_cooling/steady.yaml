vtm: 1
name: truck_cooling_steady
description: >
  The cooling module of model.yaml held at one operating point (steady_point.csv: 60 km/h,
  1400 rpm, full load, sea level, 25 degC) with the fan clutch's slip fixed by
  `fan_drive.slip` instead of the coolant temperature, so that the air flow can be set: seed
  000 section 5 says that in steady state the coolant temperature's change for a small
  change of the air flow is proportional to the inverse square of the air flow.
  scripts/truck_cooling_study runs it at several engagements and fits the exponent.
include: [model.yaml]
inputs:
  road:
    file: steady_point.csv
    time: {column: time_s, unit: s}
    columns:
      speed:     {column: speed_mps, unit: m/s}
      rpm:       {column: engine_rpm, unit: rpm}
      traction:  {column: traction_W, unit: W}
      retarder:  {column: retarder_W, unit: W}
      fuelling:  {column: fuelling, unit: "1"}
      elevation: {column: elevation_m, unit: m}
      p_amb:     {column: p_amb_Pa, unit: Pa}
      T_amb:     {column: T_amb_K, unit: K}
components:
  fan_drive: {slip: 0.4}                  # the clutch's slip, set with --set fan_drive.slip=...
  front:    {p0: "101325 Pa"}
  mid:      {p0: "101325 Pa"}
  shroud:   {p0: "101325 Pa"}
  bay:      {p0: "101325 Pa"}
  boost:    {p0: "101325 Pa"}
  manifold: {p0: "101325 Pa"}
outputs:
  traces:
    file: truck_cooling_steady.csv
    interval: "100 s"
    variables:
      - {var: housing.T, unit: degC}
      - thermostat.opening
      - radiator.cold.m_flow
      - {var: radiator.Q, unit: kW}
      - {var: cac.Q, unit: kW}
      - {var: fan.speed, unit: rpm}
  energy: {file: truck_cooling_steady_energy.csv}
simulation: {start: 0, stop: "3000 s", rtol: 1e-7, atol: 1e-7}
