name: mono
wheel_diameter: 0.2
axles:
  - {x: 0, steered: true, wheels: [0]}
