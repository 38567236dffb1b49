# A vehicle for tests/coverage/run.py only: steer limits beyond (-pi, pi) (every example vehicle's are inside),
# so the steer choice's wide branch (the search over angle + k pi, csrc/wl_kinematics.c wl_steer_pick, and the
# wide tests of wl_steer_wheel_prev) runs under the C tests.  All four wheels steered.
name: wide
wheel_diameter: 0.25
axles:
  - {x: 0.5, steered: true, wheels: [0.35, -0.35]}
  - {x: -0.5, steered: true, wheels: [0.35, -0.35]}
limits: {steer: [-3.5, 3.5]}
