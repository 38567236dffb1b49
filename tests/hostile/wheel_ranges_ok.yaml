# per-wheel steer ranges and diameters: accepted
name: rover
wheel_diameter: 0.2
axles:
  - x: 0.5
    steered: true
    wheels: [{y: 0.3, steer: [-0.4, 1.2], diameter: 0.25}, {y: -0.3, steer: [-1.2, 0.4]}]
  - x: -0.5
    wheels: [0.3, {y: -0.3, diameter: 0.15}]
