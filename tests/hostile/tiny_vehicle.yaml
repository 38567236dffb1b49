# A vehicle 2 um across (wheels a few um apart): a float build cannot tell its turns from its wheel distances.
name: tiny
wheel_diameter: 0.001
axles:
  - x: 0.000001
    steered: true
    wheels: [0.000001, -0.000001]
  - x: -0.000001
    wheels: [0.000001, -0.000001]
