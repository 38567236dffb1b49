name: train
wheel_diameter: 0.3
axles:
  - {x: 2.5, steered: true, wheels: [0.9, 0.3, -0.3, -0.9]}
  - {x: 1.5, steered: false, wheels: [0.9, 0.3, -0.3, -0.9]}
  - {x: 0.5, steered: true, wheels: [0.9, 0.3, -0.3, -0.9]}
  - {x: -0.5, steered: false, wheels: [0.9, 0.3, -0.3, -0.9]}
  - {x: -1.5, steered: true, wheels: [0.9, 0.3, -0.3, -0.9]}
  - {x: -2.5, steered: false, wheels: [0.9, 0.3, -0.3, -0.9]}
