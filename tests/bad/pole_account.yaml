# expect: 3
# message: solver failed at t = 5 s in component
# message: (largest error in account
# message: IDA_TOO_MUCH_WORK
# A heat input into a fixed temperature with a pole at t = 5 s, Q = 1 J s / (5 s - t)^2
# (its integral diverges): the accounts' error test holds the step to (5 - t) times a
# constant until t + h = t, and the failure names the account whose estimated local
# error limits it (amb,heat_out or h,heat_in: the same integral), not blk.T, the only
# state, which cools on its own (solve.c, solver_failure and quad_errors).
vtm: 1
name: pole_account
components:
  blk: {type: thermal_mass, C: "1 kJ/K", T0: "300 K"}
  amb: {type: fixed_temperature, T: "300 K"}
  g: {type: conductor, a: blk, b: amb, G: "1 W/K"}
  ng: {type: gain, input: time, k: -1}
  den: {type: sum, inputs: ["5 s", ng.y]}
  sq: {type: product, inputs: [den.y, den.y]}
  q: {type: quotient, u1: "1 J*s", u2: sq.y}
  h: {type: heat_source, node: amb, Q: q.y}
simulation: {start: 0, stop: 10}
