name: rover
wheel_diameter: 0.2
axles:
  - &a {x: 0.5, steered: true, wheels: [0.3, -0.3]}
  - {<<: *a, x: -0.5, steered: false}
