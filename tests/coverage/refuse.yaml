# A vehicle for tests/coverage/run.py only (tests/c/test_kinematics_edges.c): a car (front axle steered) whose
# velocity commands the steer limits do not admit are refused, not saturated (control.velocity_limit: refuse).
name: refuse
wheel_diameter: 0.3
axles:
  - {x: 1.0, steered: true, wheels: [0.4, -0.4]}
  - {x: 0.0, wheels: [0.4, -0.4]}
limits: {steer: [-0.5, 0.5], wheel_speed: 2.0}
control: {velocity_limit: refuse}
