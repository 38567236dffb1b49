# Six-wheel rover steered at the four corners with a fixed middle axle (Mars-rover style).
name: corner6
wheel_diameter: 0.5
axles:
  - x: 0.65
    steered: true
    wheels: [{y: 0.55, name: lf}, {y: -0.55, name: rf}]
  - x: 0.0
    wheels: [{y: 0.6, name: lm}, {y: -0.6, name: rm}]
  - x: -0.6
    steered: true
    wheels: [{y: 0.55, name: lr}, {y: -0.55, name: rr}]
limits:
  steer: [-1.5708, 1.5708]
  steer_rate: 0.3
  wheel_speed: 0.1
  wheel_accel: 0.2
control:
  steer_threshold: 0.02
  command_timeout: 10.0
