# Asymmetric partially steered vehicle: the origin is off the fixed axle, the
# wheels are not symmetric about the x-axis, and the steer limits are narrow
# and lopsided (no point turns; some goals have no 2-arc).
name: asym3
wheel_diameter: 0.25
axles:
  - x: 0.4
    steered: true
    wheels: [{y: 0.3, name: fl}, {y: -0.25, name: fr}]
  - x: -0.3
    wheels: [{y: 0.3, name: rl}, {y: -0.25, name: rr}, {y: 0.0, name: rc}]
limits:
  steer: [-0.35, 0.5]
  steer_rate: 0.8
  wheel_speed: 0.8
  wheel_accel: 0.5
