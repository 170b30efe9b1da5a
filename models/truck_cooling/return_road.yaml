vtm: 1
name: truck_cooling_return_road
description: >
  A parameter set, not a model by itself: the way back, VAIL2NREL (Vail 2534 m, over the
  pass at 3384 m, down to Denver at 1712 m), for return.yaml and return_electric.yaml.
  The air volumes start at the ambient pressure of Vail (74361 Pa, road_return.csv's
  first row).
inputs:
  road:
    file: road_return.csv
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
    interpolation: linear
components:
  front:    {p0: "74361 Pa", T0: "19.6 degC"}
  mid:      {p0: "74361 Pa", T0: "19.6 degC"}
  shroud:   {p0: "74361 Pa", T0: "19.6 degC"}
  bay:      {p0: "74361 Pa", T0: "19.6 degC"}
  boost:    {p0: "74361 Pa", T0: "19.6 degC"}
  manifold: {p0: "74361 Pa", T0: "19.6 degC"}
simulation: {start: 0, stop: "7691 s", rtol: 1e-4, atol: 1e-4}
