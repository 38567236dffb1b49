name: rover
wheel_diameter: &d 0.2
axles:
  - {x: *d, steered: true, wheels: [0.3, -0.3]}
  - {x: -0.5, wheels: [0.3, -0.3]}
