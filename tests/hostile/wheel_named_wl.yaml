name: rover
wheel_diameter: 0.2
axles:
  - x: 0.5
    steered: true
    wheels: [{y: 0.3, name: wl}, {y: -0.3, name: wr}]  # a wheel may be called wl: only the vehicle is a prefix
  - x: -0.5
    wheels: [0.3, -0.3]
