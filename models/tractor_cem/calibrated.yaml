# Parameter set written by vtm calibrate: tractor_cem with 11 parameters fitted to pto axle.
# Weighted-pooled rmse: 4.87058 before, 1.01059 after (SI). Comments give the standard errors.
# `vtm run` on this file runs the fitted model; another model can include it.
vtm: 1
name: "tractor_cem (calibrated)"
include: ["model.yaml"]
components:
  torque_base:
    k: "1866.008405876854 J"    # +- 103 J
  derate:
    k: "-3.1404471158885894 J/K"    # +- 0.333 J/K
  coolant_heat:
    k: "0.274554832034359"    # +- 0.00373
  cac_gc:
    k: "0.9789398379252852"    # +- 0.00585
  other_pumps:
    k: "42.32062748961257 N*m/rad"    # +- 5.09 N*m/rad
  oil_viscosity:
    k: "0.008424515290825987 1/K"    # +- 0.000751 1/K
  fuel_heat:
    k: "4.005654187692599 N*m/rad"    # +- 4.23 N*m/rad
  tank_heat_G:
    k: "21.64336274770509 W/K"    # +- 48.6 W/K
  condenser_heat:
    k: "3266.7371780518583 W"    # +- 1.06e+03 W
  face_velocity:
    k: "0.030868007182715443 m/rad"    # +- 0.000687 m/rad
  fan_max:
    k: "1.0963361199596753"    # +- 0.00645
