# Parameter set written by vtm calibrate: tractor_cem with 11 parameters fitted to pto axle.
# Weighted-pooled rmse: 4.87058 before, 1.01059 after (SI). Comments give the standard errors.
# `vtm run` on this file runs the fitted model; another model can include it.
vtm: 1
name: "tractor_cem (calibrated)"
include: ["model.yaml"]
components:
  torque_base:
    k: "1865.989187279906 J"    # +- 103 J
  derate:
    k: "-3.140390441875728 J/K"    # +- 0.333 J/K
  coolant_heat:
    k: "0.2745543351173702"    # +- 0.00373
  cac_gc:
    k: "0.9789406983252819"    # +- 0.00585
  other_pumps:
    k: "42.318866142138795 N*m/rad"    # +- 5.09 N*m/rad
  oil_viscosity:
    k: "0.008424341958165911 1/K"    # +- 0.000751 1/K
  fuel_heat:
    k: "4.007495881951723 N*m/rad"    # +- 4.23 N*m/rad
  tank_heat_G:
    k: "21.62194166925463 W/K"    # +- 48.5 W/K
  condenser_heat:
    k: "3266.3624034148806 W"    # +- 1.06e+03 W
  face_velocity:
    k: "0.03086783608032249 m/rad"    # +- 0.000687 m/rad
  fan_max:
    k: "1.0963363319419883"    # +- 0.00645
