# expect: 2
# message: mass must be > 0 kg, not 0 kg
# at: 8:30
vtm: 1
name: vehicle_mass_zero
plugins: [vehicle]
components:
  car: {type: vehicle, mass: "0 kg", Crr: 0.01, CdA: 0.7}
