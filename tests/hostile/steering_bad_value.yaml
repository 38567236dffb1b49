name: car
wheel_diameter: 0.3
steering: ackermann
axles:
  - {x: 1.0, steered: true, wheels: [0.5, -0.5]}
  - {x: 0.0, wheels: [0.5, -0.5]}
