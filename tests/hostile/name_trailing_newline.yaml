name: "rover\n"
wheel_diameter: 0.2
axles:
  - {x: 0, wheels: [0.3, -0.3]}
