# A four-wheel car-like vehicle (Ackermann geometry): front axle steered, rear axle fixed.
name: car4
wheel_diameter: 0.65
axles:
  - x: 2.6
    steered: true
    wheels: [{y: 0.78, name: fl}, {y: -0.78, name: fr}]
  - x: 0.0
    wheels: [{y: 0.78, name: rl}, {y: -0.78, name: rr}]
limits:
  steer: [-0.6, 0.6]
  steer_rate: 0.5
  wheel_speed: 5.0
  wheel_accel: 2.0
