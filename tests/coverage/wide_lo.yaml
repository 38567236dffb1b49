# A vehicle for tests/coverage/run.py only (tests/c/test_kinematics_edges.c): steer limits inside -pi below but
# beyond pi above (wide_hi.yaml mirrored), so a wheel's flip can lie within WL_LIMIT_EPS past the lower limit.
name: wide_lo
wheel_diameter: 0.25
axles:
  - {x: 0.5, steered: true, wheels: [0.35, -0.35]}
  - {x: -0.5, steered: true, wheels: [0.35, -0.35]}
limits: {steer: [-1.0, 3.5]}
