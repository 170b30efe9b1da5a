# expect: 2
# message: battery_off
vtm: 1
name: ev_config_band
plugins: [ev]
components:
  k: {type: cooling_config, battery: "300 K", powertrain: "300 K", battery_on: "40 degC", battery_off: "45 degC", powertrain_on: "60 degC", powertrain_off: "55 degC"}
