# JPL Rocky 8 style research rover: six wheels, every wheel steered (rocker-bogie).
name: rocky8
wheel_diameter: 0.2
axles:
  - x: 0.45
    steered: true
    wheels: [{y: 0.35, name: lf}, {y: -0.35, name: rf}]
  - x: 0.0
    steered: true
    wheels: [{y: 0.4, name: lm}, {y: -0.4, name: rm}]
  - x: -0.45
    steered: true
    wheels: [{y: 0.35, name: lr}, {y: -0.35, name: rr}]
limits:
  steer: [-1.5708, 1.5708]
  steer_rate: 1.0
  wheel_speed: 0.5
  wheel_accel: 1.0
control:
  steer_threshold: 0.05
  command_timeout: 20.0
