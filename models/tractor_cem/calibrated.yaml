# Parameter set written by vtm calibrate: tractor_cem with 12 parameters fitted to pto axle.
# Weighted-pooled rmse: 1.29149 before, 1.00941 after (SI). Comments give the standard errors.
# `vtm run` on this file runs the fitted model; another model can include it.
vtm: 1
name: "tractor_cem (calibrated)"
include: ["model.yaml"]
components:
  torque_base:
    k: "1937.8133141835278 J"    # +- 192 J
  derate:
    k: "-3.3983065661722005 J/K"    # +- 0.67 J/K
  fan_drive_power:
    k: "1.4675009752119328e-05 kg*m^2/rad^3"    # +- 0.000375 kg*m^2/rad^3
  coolant_heat:
    k: "0.2760157140121615"    # +- 0.00515
  cac_gc:
    k: "0.9770676097134647"    # +- 0.00738
  other_pumps:
    k: "42.37271807656683 N*m/rad"    # +- 5.15 N*m/rad
  oil_viscosity:
    k: "0.008430667671558067 1/K"    # +- 0.000756 1/K
  fuel_heat:
    k: "3.791365650682704 N*m/rad"    # +- 4.32 N*m/rad
  tank_heat_G:
    k: "23.972730442526625 W/K"    # +- 51.2 W/K
  condenser_heat:
    k: "3339.095943612536 W"    # +- 1.09e+03 W
  face_velocity:
    k: "0.030805870465551062 m/rad"    # +- 0.000697 m/rad
  fan_max:
    k: "1.095809447022739"    # +- 0.00659
