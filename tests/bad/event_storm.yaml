# expect: 3
# message: event storm at t =
# message: roots firing in sw in
# timeout: 20
vtm: 1
name: event_storm
# A relaxation oscillator of period 1 ns: the switch's output, lagged by 1 ns,
# is its input. No parameter is wrong on its own; the run must stop with a
# named error instead of toggling billions of times.
components:
  sw:    {type: switch, input: sense.y, on_above: 0.6, off_below: 0.4, on: 0, off: 1}
  sense: {type: lag, input: sw.y, tau: "1 ns", y0: 0.5}
  block: {type: thermal_mass, C: "10 kJ/K", T0: "30 degC"}
simulation: {stop: 100}
