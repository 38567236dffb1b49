name: rover
wheel_diameter: 0.2
axles:
  - x: 0.5
    steered: true
    wheels: [0.3, -0.3]
  - x: -0.5
    wheels: [0.3, -0.3]
control: {steer_threshold: 3.15}  # pi rounded past the bound: radians, no degrees hint
