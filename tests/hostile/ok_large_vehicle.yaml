name: truck
wheel_diameter: 2.0
axles:
  - {x: 50, steered: true, wheels: [5, -5]}
  - {x: -50, wheels: [5, -5]}
