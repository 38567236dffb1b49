# a wheel's own steer range on a wheel of a fixed axle: refused, naming the path
name: rover
wheel_diameter: 0.2
axles:
  - x: 0.5
    steered: true
    wheels: [0.3, -0.3]
  - x: -0.5
    wheels: [{y: 0.3, steer: [-0.5, 0.5]}, -0.3]
