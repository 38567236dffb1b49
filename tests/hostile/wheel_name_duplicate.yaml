name: rover
wheel_diameter: 0.2
axles:
  - x: 0.5
    steered: true
    wheels: [{y: 0.3, name: a}, {y: -0.3, name: a}]
  - x: -0.5
    wheels: [0.3, -0.3]
