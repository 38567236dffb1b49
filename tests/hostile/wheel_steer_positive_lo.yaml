# a wheel's own steer range must hold zero steer: lo < 0
name: rover
wheel_diameter: 0.2
axles:
  - x: 0.5
    steered: true
    wheels: [{y: 0.3, steer: [0.1, 1]}, -0.3]
  - x: -0.5
    wheels: [0.3, -0.3]
