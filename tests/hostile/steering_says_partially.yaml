# The file says partially steered, but the fixed axles are at two x: the kinematics classify it skid steered.
name: car
wheel_diameter: 0.3
steering: partially
axles:
  - {x: 1.0, steered: true, wheels: [0.5, -0.5]}
  - {x: 0.0, wheels: [0.5, -0.5]}
  - {x: -1.0, wheels: [0.5, -0.5]}
