name: ant
wheel_diameter: 0.001
axles:
  - {x: 0.002, steered: true, wheels: [0.001, -0.001]}
  - {x: -0.002, steered: true, wheels: [0.001, -0.001]}
