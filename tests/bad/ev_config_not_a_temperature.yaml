# expect: 2
# message: battery takes K, but this gives
vtm: 1
name: ev_config_not_a_temperature
plugins: [ev]
components:
  q: {type: product, inputs: [time], k: "1 W/s"}
  k: {type: cooling_config, battery: q.y, powertrain: "300 K", battery_on: "40 degC", battery_off: "35 degC", powertrain_on: "60 degC", powertrain_off: "55 degC"}
