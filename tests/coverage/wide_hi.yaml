# A vehicle for tests/coverage/run.py only (tests/c/test_kinematics_edges.c): steer limits beyond -pi below but
# inside pi above, so they are not narrow and a wheel's flip can lie within WL_LIMIT_EPS past the upper limit
# (wl_steer_wheel_prev's wide test of the flip near prev_steer, clamped onto the limit).  All four wheels steered.
name: wide_hi
wheel_diameter: 0.25
axles:
  - {x: 0.5, steered: true, wheels: [0.35, -0.35]}
  - {x: -0.5, steered: true, wheels: [0.35, -0.35]}
limits: {steer: [-3.5, 1.0]}
