# Two-wheel differential-drive robot (casters carry no load in the kinematics).
name: diff2
wheel_diameter: 0.066
axles:
  - x: 0.0
    wheels: [{y: 0.08, name: left}, {y: -0.08, name: right}]
limits:
  wheel_speed: 0.22
  wheel_accel: 0.5
control:
  command_timeout: 1.0
