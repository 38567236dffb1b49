# Fixed axles at two x and a steered front axle: classified skid steered, the front wheels held at 0.
# steering: skid says that is intended (no warning from generate or verify).
name: held
wheel_diameter: 0.3
steering: skid
axles:
  - {x: 0.8, steered: true, wheels: [0.4, -0.4]}
  - {x: 0.0, wheels: [0.4, -0.4]}
  - {x: -0.6, wheels: [0.4, -0.4]}
