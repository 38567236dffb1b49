# Six-wheel skid-steered rover: no steering, turns by driving the sides at different speeds.
name: skid6
wheel_diameter: 0.3
axles:
  - x: 0.4
    wheels: [0.32, -0.32]
  - x: 0.0
    wheels: [0.32, -0.32]
  - x: -0.4
    wheels: [0.32, -0.32]
limits:
  wheel_speed: 1.2
  wheel_accel: 1.5
