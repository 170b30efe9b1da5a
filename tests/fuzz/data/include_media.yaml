vtm: 1
name: included
media:
  water: {kind: liquid, rho: "1000 kg/m^3", cp: "4186 J/(kg*K)"}
components:
  wall: {type: thermal_mass, C: "2 kJ/K", T0: "25 degC"}
