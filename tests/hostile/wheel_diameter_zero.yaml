# a wheel's own diameter: a positive length
name: rover
wheel_diameter: 0.2
axles:
  - x: 0.5
    steered: true
    wheels: [0.3, -0.3]
  - x: -0.5
    wheels: [0.3, {y: -0.3, name: rr, diameter: 0}]
