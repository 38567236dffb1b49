name: rover
wheel_diameter: 0.2
axles:
  - x: 0.0
    steered: true
    wheels: [{y: 0.0, steer_offset: 0.05}]
