name: rover
wheel_diameter: 0.2
axles:
  - x: 0.5
    steered: true
    wheels: [{y: 0.3, steer_offset: 0.3}, -0.3]
  - x: -0.5
    steered: true
    wheels: [0.3, -0.3]
