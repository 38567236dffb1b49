name: rover
wheel_diameter: 123456789012345678901234567890
axles:
  - x: 0.5
    steered: true
    wheels: [0.3, -0.3]
  - x: -0.5
    wheels: [0.3, -0.3]
